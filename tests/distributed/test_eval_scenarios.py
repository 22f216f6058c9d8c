"""``eval_scenarios``: a ship run's evaluation flies a scenario file (one episode each), and a file that
cannot be read or does not fit the task is refused before anything starts."""

from __future__ import annotations

import threading
import time

import pytest

from deploy.config_loader import load_config
from distributed.checkpoints import load_run_checkpoint
from distributed.run import Trainer
from envs.ship.scenarios import Point, Scenario, Start, layout_scenarios, save_scenarios

PP = "tether/Ship-PathPlanning-v0"
SMALL = ["agent.actor_hidden=[16]", "agent.critic_hidden=[16,16]", "run.progress_bar=false"]


def _at_target(n: int) -> list[Scenario]:
    """Scenarios that start on their target: any policy succeeds in every one at the first step."""
    return [
        Scenario(name=f"at-{i}", start=Start(x=100.0 * i, y=0.0, psi=0.0), target=Point(x=100.0 * i, y=0.0))
        for i in range(n)
    ]


def _trainer(tmp_path, env_id: str, scenarios_file, *extra: str) -> Trainer:
    overrides = [f"env.id={env_id}", f"eval_scenarios={scenarios_file}", *SMALL, *extra]
    return Trainer(load_config("pendulum", overrides), tmp_path / "run")


def test_unreadable_or_unfit_scenario_files_are_refused_with_the_reason(tmp_path):
    with pytest.raises(ValueError, match=r"eval_scenarios: cannot read .*missing\.json"):
        _trainer(tmp_path, PP, tmp_path / "missing.json")
    broken = tmp_path / "broken.json"
    broken.write_text('[{"name": "a", "start": {"x": 0}')
    with pytest.raises(ValueError, match="eval_scenarios: cannot read"):
        _trainer(tmp_path, PP, broken)
    empty = tmp_path / "empty.json"
    empty.write_text("[]")
    with pytest.raises(ValueError, match="holds no scenarios"):
        _trainer(tmp_path, PP, empty)
    good = tmp_path / "good.json"
    save_scenarios(good, _at_target(2))
    with pytest.raises(ValueError, match="Pendulum-v1 is not a ship env"):
        _trainer(tmp_path, "Pendulum-v1", good)
    docks = tmp_path / "docks.json"
    save_scenarios(docks, layout_scenarios(2, seed=0))
    with pytest.raises(ValueError, match="does not fit tether/Ship-PathPlanning-v0"):
        _trainer(tmp_path, PP, docks)
    assert not (tmp_path / "run").exists()  # refused before the run wrote anything


@pytest.mark.ray
@pytest.mark.slow
@pytest.mark.timeout(600)
def test_a_ship_runs_evaluation_flies_its_scenarios(ray_local, tmp_path):
    scenarios = tmp_path / "there.json"
    save_scenarios(scenarios, _at_target(3))
    extra = ["run.max_seconds=400", "run.eval_every_s=1", "run.eval_episodes=4", "run.best_by=success",
             "actors.num_actors=1", "actors.envs_per_actor=4", "actors.warmup_steps=100",
             "replay.min_size=300"]  # fmt: skip
    trainer = _trainer(tmp_path, PP, scenarios, *extra)
    thread = threading.Thread(target=trainer.run)
    thread.start()
    task = trainer.tasks["Ship-PathPlanning-v0"]
    deadline = time.monotonic() + 300
    while task.eval_success is None and time.monotonic() < deadline and thread.is_alive():
        time.sleep(0.1)
    trainer.stop_event.set()
    thread.join(timeout=120)
    assert not thread.is_alive()
    # 4 seeded episodes with targets 1-3 km away would not all succeed, least of all untrained
    assert task.eval_success == 1.0 and task.eval_survival is not None
    _, meta = load_run_checkpoint(tmp_path / "run" / "best")
    saved = meta["tasks"]["Ship-PathPlanning-v0"]
    assert saved["eval_scenarios"] == str(scenarios) and saved["best_key"][0] == 1.0
