"""The learner's health in the run's recording, from the driver's status snapshot (see ``run.py``)."""

from __future__ import annotations

import logging
import time
from typing import Any

import rerun as rr

from actors.rerun_log.blueprint import make_blueprint, scene_kind
from actors.rerun_log.config import RerunConfig
from actors.rerun_log.sink import open_stream
from distributed.config import ExperimentConfig

log = logging.getLogger(__name__)
SCALARS = ("critic_loss", "actor_loss", "mean_q", "td_error", "version", "updates", "eval_return")


def run_blueprint(cfg: ExperimentConfig) -> Any:
    """The blueprint for this run's sim actors (ids as ``distributed.run`` names them) and its rig, whose
    MAV shares the sim MAVs' 3-D scene."""
    actors = {
        f"{t.task_name}-sim-{i}": scene_kind(t.env.id)
        for t in cfg.all_tasks()
        for i in range(t.actors.num_actors)
    }
    if cfg.rig is not None and cfg.rig.enabled:
        actors[cfg.rig.actor_id] = "mav"
    return make_blueprint(actors, cfg.rerun.env_indices, tuple(t.task_name for t in cfg.all_tasks()))


class LearnerLogger:
    """Logs each status snapshot under ``learner/``; sink errors are counted, never raised."""

    def __init__(self, rerun_cfg: RerunConfig, blueprint: Any) -> None:
        self.errors = 0
        self._carried: set[str] = set()  # replay series that have held a row: logged from then on
        try:
            self.rec = open_stream(rerun_cfg, "driver", blueprint)
        except Exception as e:  # the learner trains whether or not it can log
            log.warning("rerun: learner stream not opened: %r", e)
            self.rec = None

    def log_snapshot(self, snapshot: dict[str, Any]) -> None:
        """Updates/s, env steps/s and, per task, losses, Q, TD error, replay, sample share, lag, eval."""
        if self.rec is None or not snapshot:
            return
        rec = self.rec
        try:
            rec.set_time("wall", timestamp=time.time())
            rec.set_time("learner_update", sequence=int(snapshot["updates"]))
            rec.log("learner/updates_per_s", rr.Scalars(float(snapshot["updates_per_s"])))
            rec.log("learner/env_steps_per_s", rr.Scalars(float(snapshot["env_steps_per_s"])))
            for task, t in snapshot["tasks"].items():
                self._task(rec, f"learner/{task}", t)
        except Exception as e:
            self.errors += 1
            log.warning("rerun: learner logging failed (%d): %r", self.errors, e)

    def _task(self, rec: rr.RecordingStream, base: str, t: dict[str, Any]) -> None:
        rec.set_time("weight_version", sequence=int(t["version"]))
        for key in SCALARS:
            if t.get(key) is not None:
                rec.log(f"{base}/{key}", rr.Scalars(float(t[key])))
        total = sum(t["sampled"].values())
        for source, n in t["replay_size"].items():
            self._log_carried(rec, f"{base}/replay_size/{source}", float(n))
        for source, n in t["sampled"].items():
            self._log_carried(rec, f"{base}/sample_share/{source}", n / total if total else 0.0)
        for actor, lag in t["policy_lag"].items():
            rec.log(f"{base}/policy_lag/{actor}", rr.Scalars(float(lag)))

    def _log_carried(self, rec: rr.RecordingStream, path: str, value: float) -> None:
        """Log ``value`` once ``path`` has carried something: a source this run never fills (no rig, no
        demos) is no flat line at 0."""
        if value or path in self._carried:
            self._carried.add(path)
            rec.log(path, rr.Scalars(value))

    def close(self) -> None:
        """Flush and close the driver's stream."""
        if self.rec is not None:
            rec, self.rec = self.rec, None
            try:
                rec.flush(timeout_sec=2.0)
                rec.disconnect()
            except Exception as e:
                log.warning("rerun: closing the learner stream: %r", e)
