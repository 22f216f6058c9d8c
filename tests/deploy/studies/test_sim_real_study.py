"""The sim + real study's reading of the rig's episode log: running means and when an arm reached a return."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from deploy.studies.sim_real_study import load_arm, load_flights, parse_reference, plot


def _log(run: Path, returns: list[float], steps: int = 150) -> Path:
    (run / "spool").mkdir(parents=True)
    rows = [{"episode": i + 1, "real_steps": steps * (i + 1), "reward": r} for i, r in enumerate(returns)]
    (run / "spool" / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return run


def _capture_figures(monkeypatch: pytest.MonkeyPatch) -> list:
    """Every matplotlib figure saved from now on, kept for inspection."""
    from matplotlib.figure import Figure

    saved, savefig = [], Figure.savefig

    def keep(fig: Figure, *args: object, **kwargs: object) -> None:
        saved.append(fig)
        savefig(fig, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", keep)
    return saved


def _png_size(path: Path) -> tuple[int, int]:
    header = path.read_bytes()[:24]
    assert header[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(header[16:20], "big"), int.from_bytes(header[20:24], "big")


def test_running_mean_and_the_real_transitions_to_reach_a_return(tmp_path: Path) -> None:
    arm = load_arm("mix", _log(tmp_path / "a", [0.0, 10.0, 20.0, 30.0, 40.0]))
    np.testing.assert_allclose(arm.running_mean(2), [0.0, 5.0, 15.0, 25.0, 35.0])
    assert arm.steps_to_reach(15.0, window=2) == 450  # after the third episode
    assert arm.steps_to_reach(36.0, window=2) is None
    assert arm.steps_to_hold(15.0, window=2) == 450 and arm.steps_to_hold(36.0, window=2) is None


def test_a_tilt_penalty_is_added_back_only_to_episodes_the_safety_layer_ended_for_tilt(
    tmp_path: Path,
) -> None:
    log = tmp_path / "tilted.jsonl"
    rows = [(5.0, "tilt"), (-2.0, "tilt"), (7.0, "stale_mocap"), (30.0, None)]
    log.write_text("".join(json.dumps({"real_steps": 10 * (i + 1), "reward": r, "safety": s}) + "\n"
                           for i, (r, s) in enumerate(rows)))  # fmt: skip
    np.testing.assert_allclose(load_arm("as logged", log).returns, [5.0, -2.0, 7.0, 30.0])
    np.testing.assert_allclose(load_arm("no limit", log, tilt_penalty=10.0).returns, [15.0, 8.0, 7.0, 30.0])


def test_a_lucky_stretch_reaches_a_return_but_does_not_hold_it(tmp_path: Path) -> None:
    arm = load_arm("lucky", _log(tmp_path / "b", [0.0, 9.0, 0.0, 0.0, 5.0, 6.0]))
    assert arm.steps_to_reach(5.0, window=1) == 300  # the second episode
    assert arm.steps_to_hold(5.0, window=1) == 750  # from the fifth on


def test_the_learner_updates_come_from_the_runs_last_metrics_row(tmp_path: Path) -> None:
    run = _log(tmp_path / "c", [1.0, 2.0])
    assert load_arm("no metrics", run).updates is None
    (run / "metrics.jsonl").write_text('{"updates": 10}\n{"updates": 1200}\n')
    assert load_arm("metrics", run).updates == 1200
    (run / "metrics.jsonl").write_text('{"updates": 10}\n{"updates": 1200}\n{"upd')  # a row being written
    assert load_arm("live", run).updates == 1200
    (run / "metrics.jsonl").write_text('{"updates": 10}\n{"updat\n')
    with pytest.raises(ValueError, match=r"metrics\.jsonl: cannot read the last row"):
        load_arm("torn", run)


def test_a_missing_or_empty_episode_log_names_the_file(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"episodes\.jsonl: cannot read"):
        load_arm("x", tmp_path / "none")
    with pytest.raises(ValueError, match="no episode flown"):
        load_arm("x", _log(tmp_path / "empty", []))


def test_a_reference_return_is_read_as_return_at_real_transitions() -> None:
    assert parse_reference("7.0@22576") == (7.0, 22576)
    for bad in ("7.0", "7.0@", "x@100", "7.0@1.5"):
        with pytest.raises(argparse.ArgumentTypeError, match="expected RETURN@REAL"):
            parse_reference(bad)


def test_an_arm_can_be_a_kept_episode_log_and_flights_add_a_panel(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    log = _log(tmp_path / "run", [1.0, 3.0]) / "spool" / "episodes.jsonl"
    arm = load_arm("kept", log)
    assert arm.updates is None and list(arm.real_steps) == [150, 300]
    (tmp_path / "flights.json").write_text(json.dumps({"kept": [[150, 2.0, 0.5], [300, 4.0, 0.4]]}))
    flights = load_flights(tmp_path / "flights.json")
    assert flights["kept"].shape == (2, 3)
    figures = _capture_figures(monkeypatch)
    plot([arm], tmp_path / "fig.png", 2, "t", flights, target=2.0)
    assert _png_size(tmp_path / "fig.png") == (13 * 120, 4 * 120)  # two panels side by side, 120 dpi
    (curves, checkpoints), = (fig.axes for fig in figures)  # fmt: skip
    arm_line, target_line = curves.get_lines()
    assert arm_line.get_label() == "kept" and target_line.get_label() == "reference final return 2.0"
    np.testing.assert_array_equal(arm_line.get_xdata(), [150, 300])
    np.testing.assert_array_equal(arm_line.get_ydata(), [1.0, 2.0])  # the running mean of 2 episodes
    np.testing.assert_array_equal(target_line.get_ydata(), [2.0, 2.0])
    (flown,) = checkpoints.containers
    np.testing.assert_array_equal(flown.lines[0].get_xydata(), [[150, 2.0], [300, 4.0]])
    bars = flown.lines[2][0].get_segments()  # the error bars: mean -+ s.e. at each checkpoint
    np.testing.assert_allclose([seg[:, 1] for seg in bars], [[1.5, 2.5], [3.6, 4.4]])
    (tmp_path / "bad.json").write_text(json.dumps({"kept": [[150, 2.0]]}))
    with pytest.raises(ValueError, match=r"bad\.json: not a flights file"):
        load_flights(tmp_path / "bad.json")
