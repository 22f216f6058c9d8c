"""Open the rig for a command on the rig laptop: the real ports, or an in-process emulator behind them."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from envs.mav.config import MavConfig
from envs.mav.goals import GoalConfig
from hardware_actor.clock import RigClock
from hardware_actor.emulator.rig import EmulatorConfig, RigEmulator, emulator_config
from hardware_actor.firmware.host import build
from hardware_actor.mocap.udp_source import UdpMocapSource
from hardware_actor.rig_env import RigEnv, cli_confirm
from hardware_actor.serial_link import SerialLink

FIRMWARE_CACHE = Path.home() / ".cache" / "tether" / "firmware"
AUTO_RESET_ON_EMULATOR = (
    "auto_reset waits for the MAV to hang still, and the emulated MAV keeps swinging on its string; on the "
    "emulator its operator stand-in starts each episode, so leave auto_reset off"
)


def firmware_library(path: Path | None = None) -> Path:
    """``path`` if given, else the host firmware core built (incrementally) under ``FIRMWARE_CACHE``."""
    return path if path is not None else build(FIRMWARE_CACHE)


@dataclass(frozen=True)
class RigPorts:
    """Where the rig is: ``emulate`` runs an emulator in this process (of ``emulated_mav``, default: the
    emulator's own MAV); else ``serial`` and ``mocap_port``. ``time_scale`` > 1 only against an emulator on
    that scale (:mod:`hardware_actor.clock`)."""

    emulate: bool = False
    serial: str | None = None
    mocap_port: int = 9870
    seed: int = 0
    firmware_lib: Path | None = None
    time_scale: float = 1.0
    emulated_mav: MavConfig | None = None


@dataclass
class OpenRig:
    """An open rig: the env and, when emulated, the emulator behind it."""

    env: RigEnv
    emulator: RigEmulator | None


@contextmanager
def open_rig(
    ports: RigPorts, env_id: str, estop: Callable[[], bool], *, confirm: Callable[[], bool] = cli_confirm,
    auto_reset: bool = False, max_episode_steps: int | None = None, config: MavConfig | None = None,
    goal: GoalConfig | dict[str, Any] | None = None,
) -> Iterator[OpenRig]:  # fmt: skip
    """Mocap source, serial link (and emulator) and a :class:`RigEnv` (of the task's ``config`` and
    ``goal``) on them; all closed on exit. On the emulator its operator stand-in
    (:meth:`RigEmulator.operator_go`) replaces ``confirm``."""
    if ports.emulate and auto_reset:
        raise ValueError(AUTO_RESET_ON_EMULATOR)
    clock = RigClock(ports.time_scale)
    with ExitStack() as parts:
        mocap = parts.enter_context(
            UdpMocapSource(port=0 if ports.emulate else ports.mocap_port, clock=clock)
        )
        emulator, serial = None, ports.serial
        if ports.emulate:
            mav = ports.emulated_mav or emulator_config()
            cfg = EmulatorConfig(mocap.address, mav, seed=ports.seed, time_scale=ports.time_scale)
            emulator = parts.enter_context(RigEmulator(cfg, firmware_library(ports.firmware_lib)))
            serial, confirm = emulator.arduino.slave_path, emulator.operator_go
        if serial is None:
            raise ValueError("a serial port is needed unless the rig is emulated")
        link = SerialLink(serial, clock=clock)
        parts.callback(link.close)
        env = RigEnv(
            env_id, link, mocap, config=config, goal=goal, confirm=confirm, auto_reset=auto_reset,
            estop=estop, max_episode_steps=max_episode_steps, clock=clock,
        )  # fmt: skip
        parts.callback(env.close)
        yield OpenRig(env, emulator)
