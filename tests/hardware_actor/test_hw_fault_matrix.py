"""The rig's fault matrix (``tether rig faults``), one test per row: each flies the emulator (the real
firmware core behind a pty, mocap over UDP) with the real laptop stack through one fault and checks the
whole PPM trace against the action envelope, then the row's own outcome, on the data."""

from __future__ import annotations

from pathlib import Path

import pytest

from deploy.rig.faults.flight import LAPTOP_FAULTS, STEPS, Row
from deploy.rig.faults.matrix import ROWS, table
from envs.mav.envelope import ActionEnvelope
from hardware_actor.emulator.arduino import PpmSample
from hardware_actor.emulator.ppm_trace import envelope_violations

pytestmark = pytest.mark.firmware
IDLE = (1100, 1100, 1500, 1500)


def run(name: str, firmware_lib: Path, tmp_path: Path) -> Row:
    row = ROWS[name](firmware_lib, tmp_path)
    assert row.data.get("violations", []) == []  # no command ever moved more than the envelope allows
    return row


@pytest.mark.parametrize(("name", "n"), [("drop1", 1), ("drop2", 2), ("drop5", 5)])
def test_dropped_frames_do_not_trip_anything(name: str, n: int, firmware_lib: Path, tmp_path: Path) -> None:
    """The issue's trace: at 5 Hz one lost frame used to send the motors full -> idle -> full."""
    row = run(name, firmware_lib, tmp_path)
    (report,) = row.data["reports"]
    assert (report.steps, report.safety) == (STEPS, None) and not row.data["failsafe"]
    assert row.data["frames_lost"] == n and row.passed


def test_a_150_ms_laptop_stall_trips_nothing(firmware_lib: Path, tmp_path: Path) -> None:
    row = run("stall150", firmware_lib, tmp_path)
    assert row.data["line"].startswith(f"episode 1: {STEPS} steps") and row.data["safety"] == "None"
    assert not row.data["failsafe"] and row.passed


def test_a_400_ms_laptop_stall_fails_safe_and_stays_idle(firmware_lib: Path, tmp_path: Path) -> None:
    row = run("stall400", firmware_lib, tmp_path)
    assert row.data["failsafe"] and row.data["idle_after_failsafe"]  # latched: no full -> idle -> full
    assert row.data["safety"] in LAPTOP_FAULTS and row.passed  # the laptop saw it and stopped the episode


def test_a_cut_cable_trips_the_laptop_and_the_firmware_and_the_next_episode_rearms(
    firmware_lib: Path, tmp_path: Path
) -> None:
    row = run("cut", firmware_lib, tmp_path)
    first, second = row.data["reports"]
    assert first.safety == "telemetry_lost" and not first.terminated and first.steps < STEPS
    assert row.data["failsafe"] and (second.steps, second.safety) == (STEPS, None)
    assert row.data["link_faults"]["telemetry_lost"] >= 1 and row.passed


def test_stopped_mocap_truncates_on_stale_mocap(firmware_lib: Path, tmp_path: Path) -> None:
    row = run("mocap", firmware_lib, tmp_path)
    (report,) = row.data["reports"]
    assert report.safety == "stale_mocap" and not report.terminated and report.steps < STEPS and row.passed


def test_one_future_stamped_datagram_is_dropped_without_locking_the_stream_out(
    firmware_lib: Path, tmp_path: Path
) -> None:
    row = run("future", firmware_lib, tmp_path)
    (report,) = row.data["reports"]
    assert (report.steps, report.safety) == (STEPS, None) and row.data["clock_jump"] == 1 and row.passed


def test_a_flipped_spool_byte_loses_only_its_record(firmware_lib: Path, tmp_path: Path) -> None:
    d = run("spool_flip", firmware_lib, tmp_path).data
    assert d["corrupt"] == 1 and d["kept"] == d["records"] - 1 >= 2
    assert d["stored"] == d["flown"] - d["victim_rows"] and d["victim_rows"] >= 1


def test_a_wiped_spool_collides_with_nothing_and_a_resend_is_dropped(
    firmware_lib: Path, tmp_path: Path
) -> None:
    d = run("spool_wipe", firmware_lib, tmp_path).data
    assert d["stored"] == d["flown"] >= 2 * 8 and d["duplicates"] == 1 and d["overlap"] == 0


def test_an_unreachable_learner_holds_the_rig_idle_and_loses_nothing(
    firmware_lib: Path, tmp_path: Path
) -> None:
    row = run("learner", firmware_lib, tmp_path)
    d = row.data
    assert (d["first"].steps, d["first"].safety) == (STEPS, None)  # the episode in flight ends normally
    assert d["held"] and d["flew_after"] and [r.steps for r in d["second"]] == [STEPS]
    assert d["drained"] and d["stored"] == d["flown"] == 2 * STEPS and row.passed


@pytest.mark.slow
@pytest.mark.ray
def test_tether_rig_stop_stops_a_tether_train_flight(firmware_lib: Path, tmp_path: Path) -> None:
    row = run("estop_train", firmware_lib, tmp_path)
    d = row.data
    # the stop file is written just after a transition was spooled, so an episode is in flight: it ends
    # (on the e-stop, or on a trip that came in that same period) and no episode starts after the stop.
    # Within a period: test_hw_rig_env_clock.py on a manual clock; the wall latency: deploy.bench.rig_latency
    assert len(d["after"]) <= 1, (d["after"], d["tail"][-2000:])
    assert d["status"]["flying"] is False and d["status"]["link_faults"].get("estop", 0) <= 1
    assert "tether rig stop --clear" in d["status"]["estop"] and row.passed


def test_the_trace_check_finds_full_idle_full_and_a_reversal_without_a_hold() -> None:
    """The checker itself, on traces made by hand: what a lost frame did before the keepalive and latch."""
    envelope, period = ActionEnvelope(), 0.2
    bang = [PpmSample(0.0, (1800, 1800, 1500, 1500), False), PpmSample(0.3, IDLE, True)]
    bang.append(PpmSample(0.4, (1800, 1800, 1500, 1500), False))  # the next frame ended the failsafe
    found = envelope_violations(bang, envelope, IDLE, period)
    assert len(found) == 2 and "left idle 100 ms" in found[0] and "beyond" in found[1]
    ramp = [PpmSample(0.2 * k, (1100 + 200 * k, 1100 + 200 * k, 1500, 1500), False) for k in range(4)]
    assert envelope_violations(ramp, envelope, IDLE, period) == []
    reverse = [*ramp, PpmSample(0.8, (1500, 1500, 1500, 1500), False)]  # down at once, no hold
    found = envelope_violations(reverse, envelope, IDLE, period)
    assert [v.split(": ")[1].split(" reversed")[0] for v in found] == ["motor 0", "motor 1"]
    held = [*ramp, PpmSample(1.0, (1500, 1500, 1500, 1500), False)]  # one period held at 1700 first
    assert envelope_violations(held, envelope, IDLE, period) == []
    fast = [PpmSample(0.0, (1300, 1300, 1500, 1500), False), PpmSample(0.05, (1400, 1300, 1500, 1500), False)]
    assert len(envelope_violations(fast, envelope, IDLE, period)) == 1  # 100 us in 50 ms: twice the rate


def test_the_table_prints_every_row_with_its_verdict() -> None:
    rows = [Row("a", "b", "c", True), Row("d", "e", "f", False)]
    assert table(rows).splitlines()[2:] == ["| a | b | c | pass |", "| d | e | f | FAIL |"]
