"""RigEnv: the real rig as a Gymnasium env with the spaces and reward of the matching ``tether/MAV-*`` task.

Each ``step`` sends the safety-filtered PPM, waits for the next tick of a fixed-rate clock and observes
the newest mocap frame. The observation, the PPM cast and the reward come from ``envs.mav``; the safety
layer limits every command to the action envelope the sim trains in, with the time since the last
command. The serial link's guard (:mod:`hardware_actor.serial_link`) keeps the firmware fed between steps
and latches a link fault or the e-stop to idle at once; the next step ends the episode on it. Periods and
ages are in rig seconds on the injected :class:`hardware_actor.clock.Clock` (wall time on a real rig).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from envs.mav import ENV_IDS
from envs.mav.config import MavConfig
from envs.mav.goals import GoalConfig
from envs.mav.layout import ACT_DIM, MOCAP_DIM, OBS_DIM
from envs.mav.normalise import ObservationNormaliser
from envs.mav.ppm import PpmCast
from envs.mav.tasks import GOALS
from hardware_actor.clock import REAL_TIME, Clock
from hardware_actor.fences import task_fences
from hardware_actor.mocap.udp_source import UdpMocapSource
from hardware_actor.safety import Fence, SafetyLayer, SafetyLimits, command_dt, state_fault
from hardware_actor.serial_link import SerialLink
from hardware_actor.stillness import StillnessDetector

log = logging.getLogger(__name__)


def cli_confirm() -> bool:
    """Ask the operator on the terminal whether to start the next episode."""
    return input("MAV hanging still, motors idle. Start the next episode? [y/N] ").strip().lower() == "y"


CLOCK_CHECK_S = 1.0  # rig seconds of mocap over which the first reset compares the stamps with the clock
CLOCK_CHECK_MIN_WALL_S = 0.3  # and at least this much wall time, so that arrival jitter stays small
CLOCK_TOLERANCE = 0.2
CLOCK_CHECK_WINDOWS = 2  # consecutive windows that must all disagree before the rig refuses to fly
REARM_TIMEOUT_S = 1.0  # rig seconds the firmware has to acknowledge the re-arm frame
# Trips on the MAV's own state end the MDP, as the sim's crash does; a stale or malformed mocap, a
# non-finite action, a link fault or the e-stop stops the flight but not the MDP, so it truncates and the
# critic bootstraps. (A non-finite state is the goal's crash, so it terminates.)
TERMINAL_TRIPS = frozenset({"tilt", "geofence"})


class RigStopped(RuntimeError):
    """The e-stop was raised while waiting for the next episode to start."""


class RigClockMismatch(RuntimeError):
    """The mocap stamps do not advance at the rate of the actor's clock: different time scales."""


class RigEnv(gym.Env):
    """One real MAV. ``confirm`` gates each episode unless ``auto_reset`` (wait until it hangs still).
    ``config`` and ``goal`` (a goal config or its fields, as the sim task's ``goal=``) are the task's.

    ``fences`` overrides the geofence (``()``: none); by default it is ``limits.fences`` if any were given,
    else the task's own geometry widened by a slack (:func:`hardware_actor.fences.task_fences`). The
    envelope is always the rig's (``limits.envelope``), with the motor channels of the task's mixing.
    ``clock`` is the mocap source's too (it stamps the arrivals); faster than real time it is for an emulator
    on the same scale; the first reset checks that the mocap agrees (:class:`RigClockMismatch` otherwise,
    with the motors idle).
    """

    observation_space: spaces.Box
    action_space: spaces.Box

    def __init__(
        self,
        env_id: str,
        serial: SerialLink,
        mocap: UdpMocapSource,
        *,
        config: MavConfig | None = None,
        goal: GoalConfig | dict[str, Any] | None = None,
        limits: SafetyLimits | None = None,
        fences: tuple[Fence, ...] | None = None,
        confirm: Callable[[], bool] = cli_confirm,
        auto_reset: bool = False,
        estop: Callable[[], bool] = lambda: False,
        max_episode_steps: int | None = None,
        clock: Clock = REAL_TIME,
    ) -> None:
        goal_name, default_steps = ENV_IDS[env_id]
        self.cfg = config or MavConfig()
        self.spec_goal = GOALS[goal_name]
        self.goal = goal if isinstance(goal, GoalConfig) else self.spec_goal.config.model_validate(goal or {})
        self.cast = PpmCast(self.cfg.action, self.cfg.control_hz)
        self.normaliser = ObservationNormaliser(self.cfg)
        clip = self.normaliser.clip
        self.observation_space = spaces.Box(-clip, clip, (OBS_DIM,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (ACT_DIM,), np.float32)
        self.serial, self.mocap, self.confirm, self.auto_reset, self.estop = (
            serial,
            mocap,
            confirm,
            auto_reset,
            estop,
        )
        if mocap.clock != clock:  # its arrival stamps are the mocap's age: on another clock a stale
            raise ValueError(  # stream could read as fresh
                f"the mocap source stamps arrivals on {mocap.clock!r}, the env runs on {clock!r}: give both "
                "the same clock"
            )
        limits = limits or SafetyLimits()
        if fences is None:
            fences = limits.fences or task_fences(self.cfg, self.goal)
        motors = self.cfg.action.rig_envelope().motor_channels
        envelope = replace(limits.envelope, motor_channels=motors)
        self.safety = SafetyLayer(replace(limits, fences=fences, envelope=envelope))
        self.period = 1.0 / self.cfg.control_hz
        serial.attach(estop=estop, control_period_s=self.period)
        self._sent_at = clock.now()
        self.max_episode_steps = max_episode_steps or default_steps
        self.clock = clock
        self.clock_checked = False
        self._deadline = clock.now()
        self._steps = 0

    def _state(self) -> tuple[np.ndarray, float]:
        latest = self.mocap.latest()
        if latest is None:
            return np.full(MOCAP_DIM, np.nan), float("inf")
        age = self.clock.now() - latest.received_at  # the mocap source stamps arrivals on this clock
        return np.asarray(latest.frame.values), age

    def _tick(self) -> float:
        """Sleep to the next deadline of the fixed-rate clock; return the overrun in rig seconds (>= 0)."""
        self._deadline += self.period
        now = self.clock.now()
        if now > self._deadline:
            overrun, self._deadline = now - self._deadline, now
            return overrun
        self.clock.sleep(self._deadline - now)
        return 0.0

    def _idle(self) -> None:
        self.safety.reset()
        self._send(self.safety.ppm)

    def _send(self, ppm: tuple[int, int, int, int]) -> None:
        self.serial.command(ppm)
        self._sent_at = self.clock.now()

    def _dt(self) -> float:
        """The envelope's dt for a command now: rig seconds since the last (:func:`command_dt`)."""
        return command_dt(self.clock.now() - self._sent_at, self.period, self.safety.limits)

    def _fault(self) -> str | None:
        """An outside reason to trip: the e-stop, or the fault the serial link's guard latched."""
        return "estop" if self.estop() else self.serial.fault

    def _armed(self) -> bool:
        """Re-arm the link from idle (the deliberate step after a trip); False, logged, if it does not arm."""
        if self.serial.rearm(REARM_TIMEOUT_S):
            return True
        log.warning("the serial link did not arm (%s); the motors stay idle", self.serial.fault)
        return False

    def _wait_for_start(self) -> None:
        stillness = StillnessDetector()
        while True:
            self._idle()
            if self.estop():
                raise RigStopped("e-stop while waiting for the next episode")
            if not self.auto_reset:
                if self.confirm() and self._armed():
                    return
                continue
            state, age = self._state()
            if age >= self.safety.limits.stale_s:
                stillness.reset()
            else:
                stillness.add(self.clock.now(), state)
            if stillness.still() and self._armed():
                return
            self.clock.sleep(self.period)

    def hold_idle(self) -> None:
        """Idle the motors for one period between episodes; raises :class:`RigStopped` on the e-stop."""
        self._idle()
        if self.estop():
            raise RigStopped("e-stop while holding idle")
        self.clock.sleep(self.period)

    def _check_clock(self) -> None:
        """With the motors idle, compare how far the mocap stamps and this clock advance over
        ``CLOCK_CHECK_S``; raise :class:`RigClockMismatch` if they differ by more than 20 % in
        ``CLOCK_CHECK_WINDOWS`` windows in a row (one slow window, e.g. a CPU-starved start, passes).
        Without fresh mocap nothing is decided (the safety layer refuses a stale state) and the next
        reset asks again.
        """
        rates = []
        for _ in range(CLOCK_CHECK_WINDOWS):
            rate = self._stamp_rate()
            if rate is None:
                return
            if abs(rate - 1.0) <= CLOCK_TOLERANCE:
                self.clock_checked = True
                return
            rates.append(f"{rate:.2f}")
        raise RigClockMismatch(
            f"the mocap stamps advanced {' then '.join(rates)} s per second of this actor's clock "
            f"(time_scale {self.clock.time_scale:g}): the mocap and the actor run on different time "
            "scales; set the same time_scale on both (a real rig runs only at 1)"
        )

    def _stamp_rate(self) -> float | None:
        """Mocap stamp seconds per second of this clock over one check window (motors idle), or None
        without two distinct fresh frames."""
        span = max(CLOCK_CHECK_S, CLOCK_CHECK_MIN_WALL_S * self.clock.time_scale)
        first, end = self.mocap.latest(), self.clock.now() + span
        while self.clock.now() < end:
            self._idle()
            self.clock.sleep(min(self.period, end - self.clock.now()))
        last = self.mocap.latest()
        if first is None or last is None or last.received_at <= first.received_at:
            return None
        waited = last.received_at - first.received_at
        return (last.frame.stamp - first.frame.stamp) / waited

    def _observe(self) -> tuple[np.ndarray, np.ndarray]:
        state, _ = self._state()
        raw = np.concatenate([state, np.asarray(self.safety.ppm, np.float64)])
        return raw, self.normaliser.normalise(raw)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict]:
        """Idle the motors, wait for the operator (or stillness), then ramp to the task's trim PPM.

        Raises :class:`RigStopped` if the e-stop is raised while waiting or ramping up and
        :class:`RigClockMismatch` if the mocap runs on another time scale (the motors stay idle)."""
        super().reset(seed=seed)
        self._wait_for_start()
        if not self.clock_checked:
            self._check_clock()
        self._deadline = self._sent_at = self.clock.now()
        trim = np.asarray(self.cast.trim, np.float64)
        for _ in range(100):  # slew limited from idle to trim, then held one period: the episode starts,
            self._tick()  # as the sim's does, with no motion history (the motor-reversal hold)
            state, age = self._state()
            held = np.array_equal(self.safety.ppm, trim)
            verdict = self.safety.filter(trim, state, age, self._dt(), self._fault())
            self._send(verdict.ppm)
            if not verdict.ok or held:
                break
        if self.safety.tripped == "estop":  # stopped while ramping up: as if it had been stopped before
            self._idle()
            raise RigStopped("e-stop while the episode was starting")
        self._tick()
        self._steps = 0
        raw, obs = self._observe()
        return obs, {"obs_raw": raw, "safety": self.safety.tripped}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Send one safety-filtered PPM command, wait one period (none if the layer had already tripped:
        the episode ends at once), observe and score. The goal's crash or a trip on the MAV's state
        (``TERMINAL_TRIPS``) terminates; any other trip truncates."""
        prev_ppm = np.asarray(self.safety.ppm, np.float64)
        try:
            target = self.cast.target(prev_ppm[None], np.asarray(action, np.float64)[None])[0]
        except ValueError:
            target = np.full(4, np.nan)  # non-finite action: the safety layer trips on it
        state, age = self._state()
        already_idle = self.safety.tripped is not None  # the episode is over: no period to wait for
        verdict = self.safety.filter(target, state, age, self._dt(), self._fault())
        self._send(verdict.ppm)
        overrun = 0.0 if already_idle else self._tick()
        state, age = self._state()
        reason = self._fault() or state_fault(state, age, self.safety.limits)
        if verdict.ok and reason is not None:  # the state at the end of the period must be safe too
            verdict = self.safety.trip(reason)
            self._send(verdict.ppm)
        raw, obs = self._observe()
        terms, crash = self.spec_goal.reward(raw[None], prev_ppm[None], self.cfg, self.goal)
        self._steps += 1
        terminated = bool(crash[0]) or verdict.reason in TERMINAL_TRIPS
        truncated = not terminated and (not verdict.ok or self._steps >= self.max_episode_steps)
        if terminated or truncated:
            self._idle()
        info = {"obs_raw": raw, "safety": verdict.reason, "overrun_s": overrun, "mocap_age_s": age}
        info.update({k: float(v[0]) for k, v in terms.items()})
        return obs, float(sum(v[0] for v in terms.values())), terminated, truncated, info

    def close(self) -> None:
        """Always leave the rig idle."""
        self._idle()
