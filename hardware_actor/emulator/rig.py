"""The rig emulator: the envs.mav simulator as the world, fed by the emulated Arduino's PPM, publishing
mocap datagrams over UDP (to the actor, or to ``ros_bridge.publisher`` for the ROS path)."""

from __future__ import annotations

import socket
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from envs.mav.config import MavConfig
from envs.mav.goals import StringClimbGoal
from envs.mav.layout import MOCAP_DIM
from envs.mav.sim import MavSim
from envs.mav.tasks import hanging_start
from hardware_actor.clock import RigClock
from hardware_actor.emulator.arduino import EmulatedArduino
from hardware_actor.emulator.delay import DelayedSender
from hardware_actor.mocap.wire import MocapFrame, encode

OPERATOR_HOLD_S = 0.3  # rig seconds between the emulated operator steadying the MAV and the episode


def emulator_config(fields: dict[str, Any] | None = None) -> MavConfig:
    """The emulator's world: 100 Hz steps (one per mocap sample) and, by default, randomised parameters
    (one draw), so the emulated MAV differs from the sim actors' nominal one (a sim-to-real gap).
    ``fields`` are MavConfig fields over that (nested parts keep their other defaults)."""
    return MavConfig.model_validate({**(fields or {}), "control_hz": 100.0})


@dataclass
class EmulatorConfig:
    """Where mocap goes, the world's config and seed; ``mocap_drop`` is the chance a frame is lost and
    ``mocap_delay_s`` a transport delay added to the sim's own mocap latency (network, VRPN, ROS).
    ``time_scale`` > 1 runs the world, the firmware clock and the mocap stamps faster than real time
    (:class:`hardware_actor.clock.RigClock`); the actor must use the same scale."""

    mocap_target: tuple[str, int]
    mav: MavConfig = field(default_factory=emulator_config)
    seed: int = 0
    mocap_drop: float = 0.0
    mocap_delay_s: float = 0.0
    time_scale: float = 1.0


class RigEmulator:
    """Runs the world on its clock in a thread; ``arduino.slave_path`` is the serial port to open.

    Faults: ``pause_mocap`` (the Vicon stops streaming), ``freeze_mocap`` (it keeps streaming the last
    values with fresh stamps: a stuck tracker), ``arduino.cut`` (the serial cable is pulled).
    ``max_lag_s``: the most rig seconds the world has been behind its schedule (a CPU too slow for the
    time scale shows here). :meth:`operator_go` stands in for the operator's hands before an episode.
    """

    def __init__(self, cfg: EmulatorConfig, firmware_lib: Path) -> None:
        self.cfg = cfg
        self.clock = RigClock(cfg.time_scale)
        self.arduino = EmulatedArduino(firmware_lib, self.clock)
        self.rng = np.random.default_rng(cfg.seed)
        self.sim = MavSim(1, cfg.mav)
        self.sim.reset(np.ones(1, bool), self.rng, hanging_start(self.sim, StringClimbGoal(), 1, self.rng))
        self.pause_mocap = threading.Event()
        self.freeze_mocap = threading.Event()
        self._steady, self._steadied = threading.Event(), threading.Event()
        self.frames_sent = 0
        self.max_lag_s = 0.0
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._delay = DelayedSender(self._sock, self.clock.wall(cfg.mocap_delay_s))
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="rig-emulator", daemon=True)
        self._thread.start()

    def operator_go(self, timeout_s: float = 5.0) -> bool:
        """What the operator does before confirming an episode (the motors idle): catch the MAV, hold it
        until the wings stop, let it hang at rest on the string (same physics, no new parameter draw),
        and go ``OPERATOR_HOLD_S`` later, once the mocap's differenced rates have settled. Returns True
        once done (the ``confirm`` of :class:`~hardware_actor.rig_env.RigEnv` on the emulator); False if
        the world did not answer."""
        self._steadied.clear()
        self._steady.set()
        if not self._steadied.wait(timeout_s):
            return False
        self.clock.sleep(OPERATOR_HOLD_S)
        return True

    def _hang_still(self) -> None:
        rows, s = np.ones(1, bool), self.sim.state
        s.p[:, rows], s.q[:, rows] = self.sim.hanging_pose(np.zeros((2, 1)), rows)
        s.v[:, rows], s.w[:, rows] = 0.0, 0.0
        s.f[:, rows], s.delta_dot[:, rows] = 0.0, 0.0  # held until the idle wings stopped

    def close(self) -> None:
        """Stop the world and the Arduino."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._delay.close()
        self.arduino.close()
        self._sock.close()

    def __enter__(self) -> RigEmulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _run(self) -> None:
        period, clock = 1.0 / self.cfg.mav.control_hz, self.clock
        deadline = clock.now()
        seq, values = 0, tuple[float, ...]()  # no mocap frame yet
        while not self._stop.is_set():
            if self._steady.is_set():
                self._hang_still()
                self._steady.clear()
                self._steadied.set()
            ppm, _ = self.arduino.channels()
            self.sim.ppm[0] = ppm
            self.sim.step(np.zeros((1, 4)))  # the PPM is already absolute: a zero action keeps it
            if not (self.freeze_mocap.is_set() and values):
                values = tuple(float(v) for v in self.sim.observe_raw()[0, :MOCAP_DIM])
            if not self.pause_mocap.is_set() and self.rng.random() >= self.cfg.mocap_drop:
                self._delay.put(encode(MocapFrame(seq, clock.stamp(), values)), self.cfg.mocap_target)
                self.frames_sent += 1
            seq += 1
            deadline += period
            self.max_lag_s = max(self.max_lag_s, clock.now() - deadline)
            clock.wait(self._stop, deadline - clock.now())
