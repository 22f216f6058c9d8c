"""The hardware actor logs every step into the run's recording: the real ``HardwareActor`` flying the rig
emulator (real firmware C core over a pty, UDP mocap), its .rrd read back with rerun's reader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from actors.chunker import TransitionChunker
from actors.noise import ActionNoise, NoiseConfig
from actors.policy import LocalPolicy
from actors.rerun_log.config import RerunConfig
from actors.rerun_log.rig_scene import rig_logger
from hardware_actor.actor import HardwareActor
from hardware_actor.rig_env import RigEnv
from hardware_actor.spool import SpoolSender, TransitionSpool
from tests.rerun.helpers import columns_by_entity, rows_by_entity

pytestmark = pytest.mark.firmware
BASE = "/actors/rig/env-0"


def test_hardware_actor_logs_every_step_and_the_safety_trip(emulated, tmp_path: Path) -> None:
    emu, link, mocap = emulated
    env = RigEnv("tether/MAV-StringClimb-v0", link, mocap, confirm=lambda: True, max_episode_steps=4)
    cfg = RerunConfig(recording_id="run-1", rrd_dir=str(tmp_path / "rerun"))  # defaults: every 10th episode
    logger = rig_logger(cfg, "rig", env.cfg, env.goal)  # ... but the rig logs all of them
    spool = TransitionSpool(tmp_path / "spool", "rig")
    actor = HardwareActor(
        env, LocalPolicy(23, 4, (16,)),
        ActionNoise(NoiseConfig(kind="gaussian", sigma=0.1), 1, 4, np.random.default_rng(0)),
        TransitionChunker(1, 23, 4, gamma=0.99, n_step=1, chunk_size=2, source="real", actor_id="rig"),
        spool, SpoolSender(spool, lambda rec: None, retry_s=0.01), lambda version: None, logger=logger,
    )  # fmt: skip
    reports = [actor.run_episode(), actor.run_episode()]
    emu.pause_mocap.set()  # stale mocap: the third episode ends on a safety trip
    reports.append(actor.run_episode())
    actor.close()  # closes the logger: the .rrd gets its footer

    steps = sum(r.steps for r in reports)
    trips = sum(r.safety is not None for r in reports)  # a loaded machine may trip on stale mocap earlier
    assert reports[2].safety is not None
    inner = logger.logger  # the RolloutLogger behind the off-thread queue
    assert logger.dropped == inner.errors == 0 and inner.logged_steps == inner.steps == steps
    rrd = tmp_path / "rerun" / "rig.rrd"
    rows, cols = rows_by_entity(rrd), columns_by_entity(rrd)
    for entity in ("mav/body", "mav/string", "mav/trail", "series/ppm_us", "series/reward_terms",
                   "series/altitude_m", "series/reward", "series/safety_ok", "series/safety_trips",
                   "series/overrun_ms", "series/mocap_age_ms"):  # fmt: skip
        assert rows[f"{BASE}/{entity}"] == steps, entity
    assert rows[f"{BASE}/episode_return"] == 3
    assert rows[f"{BASE}/safety"] == trips and "TextLog:text" in cols[f"{BASE}/safety"]
    assert "Transform3D:translation" in cols[f"{BASE}/mav/body"]
    assert {"Boxes3D:half_sizes", "LineStrips3D:strips"} <= cols[f"{BASE}/mav/room"] | cols[
        f"{BASE}/mav/domain"
    ]
    assert {"wall", "env_step", "weight_version"} <= cols[f"{BASE}/series/safety_ok"]
    assert f"{BASE}/mav/body/thrust" not in cols  # the rig has no thrust estimate
