"""Live rollout inspection with Rerun: one recording per run, shared by the driver and every actor.

Nothing here imports Ray. ``config`` (the ``rerun:`` section) is cheap to import; the logging modules
import ``rerun``. See ``README.md`` for modes, the entity layout and the benchmark.
"""
