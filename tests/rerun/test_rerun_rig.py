"""The hardware actor's logging against the rig emulator: real RigEnv, real firmware core, UDP mocap."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from actors.rerun_log.config import RerunConfig
from actors.rerun_log.logger import RolloutLogger
from actors.rerun_log.mav_scene import MavPainter
from tests.rerun.helpers import columns_by_entity, rows_by_entity

pytestmark = pytest.mark.firmware
STEPS = 4


@pytest.fixture(scope="module")
def firmware_lib(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from hardware_actor.firmware.host import build

    out = tmp_path_factory.mktemp("firmware")
    build(out, "host")  # the host library only: no AVR toolchain needed
    return out / "librigcore.so"


def test_rig_logs_every_step_into_the_mav_scene(firmware_lib: Path, tmp_path: Path) -> None:
    from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator
    from hardware_actor.mocap.udp_source import UdpMocapSource
    from hardware_actor.rig_env import RigEnv
    from hardware_actor.serial_link import SerialLink

    cfg = RerunConfig(recording_id="run-1", rrd_dir=str(tmp_path))  # defaults: every 10th episode of env 0
    with UdpMocapSource() as mocap, RigEmulator(EmulatorConfig(mocap.address), firmware_lib) as emu:
        link = SerialLink(emu.arduino.slave_path)
        assert mocap.wait_for(0, timeout=5.0) is not None
        env = RigEnv("tether/MAV-StringClimb-v0", link, mocap, confirm=lambda: True, max_episode_steps=STEPS)
        logger = RolloutLogger.open(cfg, "rig", MavPainter(env.cfg, env.goal), 1, log_all=True)
        for _ in range(2):  # two episodes: log_all overrides every_k_episodes
            obs, _ = env.reset()
            done, steps = False, 0
            while not done:
                action = np.zeros(4)
                next_obs, reward, terminated, truncated, info = env.step(action)
                logger.log_single(obs, action, reward, terminated, truncated, info, 3)
                obs, done, steps = next_obs, terminated or truncated, steps + 1
        logger.close()
        link.close()
    rrd = tmp_path / "rig.rrd"
    rows, cols = rows_by_entity(rrd), columns_by_entity(rrd)
    base = "/actors/rig/env-0"
    assert logger.errors == 0 and logger.logged_steps == rows[f"{base}/mav/body"] >= 2
    assert rows[f"{base}/series/reward_terms"] == rows[f"{base}/series/ppm_us"] == logger.logged_steps
    assert rows[f"{base}/episode_return"] == 2
    assert f"{base}/mav/body/thrust" not in cols  # the rig has no thrust estimate
