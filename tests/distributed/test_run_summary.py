"""A run's closing lines and ``RUN_DIR/summary.json``: where its checkpoints are, its best evaluation,
why it stopped, and the commands to evaluate and view it."""

from __future__ import annotations

import json

import pytest

from deploy.cli import main
from deploy.evaluate_checkpoint import evaluate_checkpoint
from distributed.config import ExperimentConfig
from distributed.evaluation import EVAL_SEED_OFFSET
from distributed.local_run import LocalTrainer
from distributed.run_summary import BestEval, ReferenceEval, RunSummary, summary_lines, write_summary

QUICK = [
    "agent.actor_hidden=[32, 32]",
    "agent.critic_hidden=[32, 32]",
    "actors.num_actors=1",
    "replay.min_size=300",
    "run.progress_bar=false",
]


def _train_local(run_dir, *args: str) -> int:
    sets = [a for s in QUICK for a in ("--set", s)]
    return main(["train", "--local", "--config", "pendulum", "--run-dir", str(run_dir), *sets, *args])


@pytest.mark.timeout(120)
def test_a_limit_stop_prints_and_writes_where_the_run_is_and_its_best(tmp_path, capsys) -> None:
    run_dir = tmp_path / "run"
    assert (
        _train_local(
            run_dir, "--max-env-steps", "800", "--set", "run.eval_every_s=0.5", "--set", "run.eval_episodes=2"
        )
        == 0
    )
    out = capsys.readouterr().out
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["stop_reason"] == "reached max_env_steps=800" and summary["updates"] > 0
    assert summary["checkpoint"] == str(run_dir / "checkpoint") and summary["best_dir"] == str(
        run_dir / "best"
    )
    (best,) = summary["best"]
    assert best["task"] == "Pendulum-v1" and best["best_by"] == "return"
    assert best["value"] == best["mean_return"] < 0 and 0 <= best["env_steps"] <= summary["env_steps"]
    assert summary["no_update"] is None
    assert summary["eval_command"] == f"tether eval --checkpoint {run_dir / 'best'}"
    assert summary["view_commands"] == [f"tether view {run_dir}", f"tether view {run_dir} --web"]
    for line in (
        "stopped: reached max_env_steps=800",
        f"best: {run_dir / 'best'}",
        f"  Pendulum-v1: best evaluation mean return {best['mean_return']:.2f} at {best['env_steps']} env",
        f"evaluate: tether eval --checkpoint {run_dir / 'best'}",
        f"view: tether view {run_dir} --web",
    ):
        assert line in out, (line, out)
    assert not list(run_dir.glob(".summary.json.tmp-*"))  # written through a temp file, renamed


@pytest.mark.timeout(60)
def test_a_run_stopped_before_its_first_update_says_why(tmp_path, capsys) -> None:
    run_dir = tmp_path / "run"
    assert _train_local(run_dir, "--max-env-steps", "100", "--rerun", "off") == 0
    out = capsys.readouterr().out
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["updates"] == 0 and summary["checkpoint"] == str(run_dir / "checkpoint")
    assert "fewer than replay.min_size=300" in summary["no_update"]
    assert "the learner never updated: the replay held" in out
    assert summary["view_commands"] == []  # nothing recorded


def test_the_lines_of_a_diverged_run_without_a_checkpoint(tmp_path) -> None:
    summary = RunSummary(
        run_dir=str(tmp_path),
        stop_reason="learner diverged (critic loss is nan)",
        env_steps=5000,
        updates=700,
        elapsed_s=3725.0,
        checkpoint=None,
        best_dir=None,
        best=(BestEval("ship", "success", 0.5, -12.0, 4000, 61.0),),
        references=(ReferenceEval("ship", "deploy/policies/Ship-X", "success", 0.995, 80.0),),
        no_update=None,
        eval_command=None,
        view_commands=(),
    )
    lines = summary_lines(summary)
    assert lines[:2] == [
        "run finished: 5000 env steps, 700 updates in 1:02:05",
        f"stopped: {summary.stop_reason}",
    ]
    assert "checkpoint: none written" in lines
    assert "  ship: best evaluation success 50.0% (mean return -12.00) at 4000 env steps, 0:01:01" in lines
    assert "  ship: deploy/policies/Ship-X on the same evaluation: success 99.5% (mean return 80.00)" in lines
    assert not any(x.startswith(("evaluate:", "view:")) for x in lines)
    assert json.loads(write_summary(summary).read_text())["best"][0]["value"] == 0.5


@pytest.mark.timeout(120)
def test_compare_with_flies_the_reference_on_the_runs_own_evaluation_at_the_end(tmp_path, capsys) -> None:
    """The reference's figure is the one ``tether eval`` gives it on the run's evaluation episodes."""
    first, second = tmp_path / "first", tmp_path / "second"
    assert _train_local(first, "--max-env-steps", "400") == 0
    evals = ["--set", "run.eval_episodes=3", "--set", "run.eval_every_s=0.5", "--set", "run.seed=4"]
    assert (
        _train_local(second, "--max-env-steps", "400", "--set", f"compare_with={first}/checkpoint", *evals)
        == 0
    )
    out = capsys.readouterr().out
    (ref,) = json.loads((second / "summary.json").read_text())["references"]
    independent, _ = evaluate_checkpoint(first / "checkpoint", episodes=3, seed=4 + EVAL_SEED_OFFSET)
    assert ref["task"] == "Pendulum-v1" and ref["policy"] == f"{first}/checkpoint"
    assert ref["value"] == ref["mean_return"] == pytest.approx(independent.mean_return, rel=1e-6)
    assert (
        f"  Pendulum-v1: {first}/checkpoint on the same evaluation: mean return {ref['mean_return']:.2f}"
        in out
    )


def test_a_reference_that_does_not_fit_the_task_is_refused_before_the_run_starts(tmp_path) -> None:
    cfg = ExperimentConfig.model_validate(
        {"env": {"id": "Pendulum-v1"}, "compare_with": "deploy/policies/Ship-PathPlanning-v0"}
    )
    with pytest.raises(ValueError, match=r"compare_with: deploy/policies/Ship-PathPlanning-v0 maps \d+ obs"):
        LocalTrainer(cfg, tmp_path / "run")
    with pytest.raises(ValueError, match="compare_with: cannot load nowhere"):
        LocalTrainer(cfg.model_copy(update={"compare_with": "nowhere"}), tmp_path / "run")
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "meta.json").write_text('{"config": {"agent": {"tau": "fast"}}, "tasks": {}}')
    with pytest.raises(ValueError, match=f"^compare_with: cannot load {broken}: [^\n]+$"):
        LocalTrainer(cfg.model_copy(update={"compare_with": str(broken)}), tmp_path / "run")
    assert not (tmp_path / "run").exists()  # refused before the run folder was made


@pytest.mark.timeout(120)
def test_a_ctrl_c_during_the_reference_flight_skips_it_and_still_writes_the_summary(
    tmp_path, monkeypatch
) -> None:
    import distributed.run_loop

    def interrupted(*_args):
        raise KeyboardInterrupt

    monkeypatch.setattr(distributed.run_loop, "fly_references", interrupted)
    first, second = tmp_path / "first", tmp_path / "second"
    assert _train_local(first, "--max-env-steps", "400") == 0
    assert _train_local(second, "--max-env-steps", "400", "--set", f"compare_with={first}/checkpoint") == 0
    summary = json.loads((second / "summary.json").read_text())
    assert summary["references"] == [] and summary["stop_reason"] == "reached max_env_steps=400"
