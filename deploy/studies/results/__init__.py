"""``tether results``: re-fly every shipped policy on pre-stated test seeds and write the results table.

``plan.yaml`` states every row before anything is flown; ``plan.py`` reads it, ``fly.py`` flies a row's
policies and baselines, ``stats.py`` gives the intervals, ``table.py`` judges the goals and renders the
markdown, ``run.py`` writes ``results.json``, ``results.md`` and the README block.
"""
