"""The ``tether`` command line as a user runs it: config errors, a short run, eval, corrupt checkpoints."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from deploy.config_loader import ConfigError, load_config

TETHER = [sys.executable, "-m", "deploy.cli"]
ROOT = Path(__file__).resolve().parents[2]


def _tether(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([*TETHER, *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT)


@pytest.mark.parametrize(
    ("content", "overrides", "message"),
    [
        ("agent: {taux: 0.1}\n", [], "agent.taux: unknown key"),
        ("agent: {tau: fast}\n", [], "agent.tau: Input should be a valid number"),
        ("replay: {capacity: -5}\n", [], "replay.capacity: Input should be greater than or equal to 1"),
        ("env: {id: Pendulum-v1}\n", ["actors.num_actors=lots"], "actors.num_actors"),
        ("env: [1, 2\n", [], "not valid YAML"),
        ("", ["agent"], "expected KEY=VALUE"),
    ],
)
def test_config_errors_name_the_field(tmp_path, content, overrides, message):
    path = tmp_path / "bad.yaml"
    path.write_text(content)
    with pytest.raises(ConfigError, match=message.replace("(", r"\(")) as err:
        load_config(path, overrides)
    assert "\n" not in str(err.value)


def test_set_overrides_any_field_and_configs_resolve_by_name():
    cfg = load_config(
        "pendulum", ["env.id=Pendulum-v1", "agent.tau=0.02", "replay.source_fractions={real: 0.5}"]
    )
    assert cfg.agent.tau == 0.02 and cfg.replay.source_fractions == {"real": 0.5}
    for name in ("laptop", "pendulum", "mav_string_climb", "multitask"):
        assert load_config(name).all_tasks()


def test_cli_refuses_bad_config_before_starting(tmp_path):
    out = _tether("train", "--config", str(tmp_path / "missing.yaml"), "--run-dir", str(tmp_path / "r"))
    assert out.returncode == 2
    assert (
        out.stderr.strip().splitlines()[-1]
        == f"tether: error: config file not found: {tmp_path / 'missing.yaml'}"
    )
    assert not (tmp_path / "r").exists()


def test_best_by_success_needs_an_env_that_reports_success(tmp_path):
    out = _tether(
        "train", "--config", "pendulum", "--set", "run.best_by=success", "--run-dir", str(tmp_path / "r")
    )
    assert out.returncode == 2
    assert "run.best_by: success, but Pendulum-v1 reports no info['success']" in out.stderr
    assert not (tmp_path / "r").exists()


@pytest.mark.ray
@pytest.mark.slow
def test_short_train_then_eval_json_and_corrupt_checkpoint(tmp_path):
    run_dir = tmp_path / "run"
    out = _tether(  # one process (--local): a Ray run's CLI is the SIGTERM test's
        "train",
        "--local",
        "--config",
        "pendulum",
        "--run-dir",
        str(run_dir),
        "--max-env-steps",
        "1500",
        "--set",
        "run.progress_bar=false",
        "--set",
        "replay.min_size=500",
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert (run_dir / "checkpoint" / "meta.json").is_file() and (run_dir / "metrics.jsonl").is_file()

    ev = _tether(
        "eval", "--checkpoint", str(run_dir / "checkpoint"), "--episodes", "3", "--seed", "1", "--json"
    )
    assert ev.returncode == 0, ev.stderr[-3000:]
    result = json.loads(ev.stdout.strip().splitlines()[-1])
    assert set(result) == {"env_id", "episodes", "mean_return", "std_return", "success_rate", "survival_rate"}
    assert result["env_id"] == "Pendulum-v1" and result["episodes"] == 3
    assert result["success_rate"] is None and result["survival_rate"] == 1.0  # only time limits end it
    assert -2000 < result["mean_return"] < 0
    again = _tether(
        "eval", "--checkpoint", str(run_dir / "checkpoint"), "--episodes", "3", "--seed", "1", "--json"
    )
    assert json.loads(again.stdout.strip().splitlines()[-1]) == result  # deterministic policy, same seed

    pt = run_dir / "checkpoint" / "Pendulum-v1.pt"
    pt.write_bytes(pt.read_bytes()[:100])
    bad = _tether("eval", "--checkpoint", str(run_dir / "checkpoint"), "--json")
    assert bad.returncode == 2
    assert "Pendulum-v1.pt: cannot load checkpoint tensors" in bad.stderr


def test_rerun_off_survives_yaml(tmp_path):
    path = tmp_path / "r.yaml"
    path.write_text("rerun: {mode: off}\n")  # YAML 1.1 reads this off as False
    assert load_config(path).rerun.mode == "off"
    assert load_config("pendulum", ["rerun.mode=off"]).rerun.mode == "off"


@pytest.mark.ray
@pytest.mark.slow
def test_sigterm_stops_a_run_cleanly_with_a_final_checkpoint(tmp_path):
    run_dir = tmp_path / "run"
    args = ["train", "--config", "pendulum", "--run-dir", str(run_dir), "--set", "run.progress_bar=false"]
    proc = subprocess.Popen(
        [*TETHER, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT
    )
    try:
        while not _has_trained(run_dir / "metrics.jsonl"):  # training, not still starting Ray
            with pytest.raises(subprocess.TimeoutExpired):  # the run must not end by itself
                proc.wait(timeout=0.5)
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=180)
    finally:
        proc.kill()
    assert proc.returncode == 0, err[-3000:]
    assert "stopping (SIGTERM)" in err and "run finished:" in out
    assert "constructor arguments in the object store" not in err  # sim actors take the others by name
    assert json.loads((run_dir / "checkpoint" / "meta.json").read_text())["env_steps"] > 0
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["stop_reason"] == "SIGTERM" and summary["env_steps"] > 0
    for line in ("stopped: SIGTERM", f"checkpoint: {run_dir / 'checkpoint'}", f"view: tether view {run_dir}"):
        assert line in out.splitlines(), (line, out)
    assert f"evaluate: tether eval --checkpoint {summary['best_dir'] or summary['checkpoint']}" in out


def _has_trained(metrics: Path) -> bool:
    lines = metrics.read_text().split("\n")[:-1] if metrics.is_file() else []  # the last may be partial
    return any(json.loads(x)["env_steps"] > 0 for x in lines)


def test_eval_and_results_fly_on_one_torch_thread(monkeypatch, capsys):
    """Small-batch inference, as in the actors: a second thread only spins on a loaded machine."""
    import torch

    from deploy.cli import main

    calls: list[int] = []
    monkeypatch.setattr(torch, "set_num_threads", calls.append)
    policy = str(ROOT / "deploy" / "policies" / "MAV-Waypoint-v0")
    assert main(["eval", "--checkpoint", policy, "--episodes", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["episodes"] == 1
    assert calls == [1]
    assert main(["results", "--rows", "no-such-row"]) == 2  # refused before anything flies
    assert "--rows: no such rows ['no-such-row']" in capsys.readouterr().err
    assert calls == [1, 1]
