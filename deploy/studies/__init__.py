"""The research scripts behind ``RESULTS.md`` (baselines, studies, demonstrations, plots), with their
``figures/`` and ``logs/``."""
