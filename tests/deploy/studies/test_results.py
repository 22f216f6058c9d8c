"""``tether results``: the plan's rows and seeds, the goal verdicts, the rendered table and the README
block (no flying), and ``--quick`` (slow: it flies)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from pydantic import ValidationError

from deploy.cli import main
from deploy.studies.results.fly import POLICIES, scenarios
from deploy.studies.results.plan import Goal, Plan, load_plan
from deploy.studies.results.run import OUT, README, run_results
from deploy.studies.results.stats import Estimate
from deploy.studies.results.table import readme_block, render, replace_block, threshold, verdict
from envs.ship.scenarios import load_scenarios

SUITES = Path(__file__).resolve().parents[3] / "envs" / "ship" / "suites"
# every seed used before the plan: training (run.seed), in-run evaluation, validation suites, the
# shipped test suites, the shipped-policy checks and the re-checks of issue 27
USED_SEEDS = {0, 1, 2, 3, 7, 123, 12345}
PLAN = load_plan()


def test_every_shipped_policy_has_a_row_and_every_row_a_shipped_policy() -> None:
    shipped = {str(p.parent.relative_to(POLICIES)) for p in POLICIES.rglob("meta.json")}
    planned = {folder for row in PLAN.rows for folder in row.policies}
    assert planned == shipped


def test_test_seeds_are_new() -> None:
    assert PLAN.seeds() and not PLAN.seeds() & USED_SEEDS
    assert min(PLAN.seeds()) >= 9_000_000


def test_ship_test_suites_share_no_scenario_with_the_shipped_suites() -> None:
    def geometry(scenario) -> str:
        return scenario.model_copy(update={"name": ""}).model_dump_json()

    shipped = {geometry(s) for f in SUITES.glob("*.json") for s in load_scenarios(f)}
    for row in PLAN.rows:
        if row.test.seed is not None and row.test.suite is not None:
            drawn = scenarios(row, row.test.episodes or 0)
            assert len(drawn) == row.test.episodes
            assert not {geometry(s) for s in drawn} & shipped, row.name
            assert scenarios(row, 3) == scenarios(row, 3)  # drawn deterministically at run time


def test_the_plan_refuses_a_goal_on_a_baseline_it_does_not_fly_and_a_seeded_fixed_suite() -> None:
    row = PLAN.rows[0].model_dump()
    with pytest.raises(ValidationError, match="not flown"):
        Plan.model_validate(
            {**PLAN.model_dump(), "rows": [{**row, "goal": {"text": "x", "weights": {"attitude_pd": 1}}}]}
        )
    with pytest.raises(ValidationError, match="ship-seed"):
        Plan.model_validate(
            {**PLAN.model_dump(), "rows": [{**row, "test": {"suite": "ship-seed", "seed": 5}}]}
        )


def test_a_goal_is_met_only_when_the_interval_clears_it() -> None:
    bar = threshold(Goal(text="80 %", at_least=0.8), {})
    assert verdict(Estimate(0.9, 0.81, 0.95), bar) == "met"
    assert verdict(Estimate(0.85, 0.76, 0.9), bar) == "not resolved"  # the point clears it, the interval not
    assert verdict(Estimate(0.7, 0.6, 0.79), bar) == "missed"


def test_a_ratio_goal_counts_the_baselines_interval_against_the_policy() -> None:
    goal = Goal(text="3 x fixed over random", weights={"best_fixed_throttle": 3.0, "random": -2.0})
    bar = threshold(
        goal, {"best_fixed_throttle": Estimate(2.0, 1.0, 3.0), "random": Estimate(-1.0, -2.0, 0.0)}
    )
    assert (bar.value, bar.low, bar.high) == (8.0, 3.0, 13.0)
    assert verdict(Estimate(20.0, 13.0, 25.0), bar) == "met"
    assert verdict(Estimate(20.0, 12.9, 25.0), bar) == "not resolved"
    assert verdict(Estimate(2.0, 1.0, 2.9), bar) == "missed"


def _record(values: list[float]) -> dict:
    return {
        "episodes": 10,
        "policies": {
            f"P{i}": {"training_seed": i, "value": v, "low": v - 0.05, "high": v + 0.03}
            for i, v in enumerate(values)
        },
        "baselines": {"random": {"value": 0.0, "low": 0.0, "high": 0.1}},
        "best_throttle_us": None,
        "seconds": 1.0,
    }


def test_the_table_has_every_planned_row_and_says_one_training_seed_is_not_a_headline() -> None:
    row = next(r for r in PLAN.rows if r.name == "mav-free-flight-5hz")
    md = render(PLAN, {"quick": False, "rows": {row.name: _record([0.765])}})
    assert all(r.what in md for r in PLAN.rows)
    assert md.count("not flown yet") == len(PLAN.rows) - 1
    line = next(line for line in md.splitlines() if line.startswith(f"| {row.what}"))
    assert "1 (seed 0): not a headline" in line and "76.5 % (71.5-79.5)" in line and "**missed**" in line


def test_three_training_seeds_give_mean_and_range() -> None:
    row = next(r for r in PLAN.rows if r.name == "mav-free-flight-5hz")
    md = render(PLAN, {"quick": False, "rows": {row.name: _record([0.96, 0.9, 0.87])}})
    line = next(line for line in md.splitlines() if line.startswith(f"| {row.what}"))
    assert "91.0 % (range 87.0-96.0)" in line and "3: mean and range" in line and "**met**" in line
    assert "seed 0 96.0 % (91.0-99.0), seed 1 90.0 % (85.0-93.0), seed 2 87.0 % (82.0-90.0)" in line


def test_replace_block_keeps_everything_outside_the_markers() -> None:
    text = "a\n<!-- results:begin -->\nold\n<!-- results:end -->\nb\n"
    new = replace_block(text, "new\n")
    assert new == "a\n<!-- results:begin -->\nnew\n<!-- results:end -->\nb\n"
    assert readme_block(new) == "new\n"


def test_the_readme_block_is_the_table_of_the_committed_results() -> None:
    results = json.loads((OUT / "results.json").read_text())
    assert not results["quick"]
    assert readme_block(README.read_text()) == render(PLAN, results) == (OUT / "results.md").read_text()


def test_rows_refuses_a_row_the_plan_has_not_and_a_kept_table_of_the_other_kind(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"--rows: no such rows \['nope'\]; the plan has \["):
        run_results(quick=False, out=tmp_path, only=["ship-seed", "nope"])
    (tmp_path / "results.json").write_text(json.dumps({"quick": True, "rows": {}}))
    with pytest.raises(ValueError, match=r"results\.json is a quick run; use another --out"):
        run_results(quick=False, out=tmp_path, only=["ship-seed"])
    assert json.loads((tmp_path / "results.json").read_text()) == {"quick": True, "rows": {}}  # untouched
    cut = '{"quick": false, "rows": {"ship-seed"'  # a table cut short
    (tmp_path / "results.json").write_text(cut)
    with pytest.raises(ValueError, match=r"results\.json is not a results table \(JSONDecodeError: "):
        run_results(quick=False, out=tmp_path, only=["ship-seed"])
    assert (tmp_path / "results.json").read_text() == cut  # kept as it was


@pytest.mark.slow  # flies the cheapest row whole: 200 free flights and their baselines, 9-11 s
def test_rows_reflies_only_the_named_rows_and_keeps_the_others(tmp_path: Path) -> None:
    row = "mav-free-flight-5hz"
    committed = json.loads((OUT / "results.json").read_text())
    marked = {name: {**record, "seconds": -1.0} for name, record in committed["rows"].items()}
    (tmp_path / "results.json").write_text(json.dumps({**committed, "rows": marked}))
    run_results(quick=False, out=tmp_path, only=[row])
    after = json.loads((tmp_path / "results.json").read_text())["rows"]
    assert list(after) == [r.name for r in PLAN.rows if r.name in committed["rows"]]  # plan order
    assert {k: v for k, v in after.items() if k != row} == {k: v for k, v in marked.items() if k != row}
    assert after[row]["seconds"] >= 0  # re-flown, and flying is deterministic
    assert after[row]["policies"] == committed["rows"][row]["policies"]
    assert after[row]["baselines"] == committed["rows"][row]["baselines"]
    assert (tmp_path / "results.md").read_text() == render(PLAN, {"quick": False, "rows": after})


@pytest.mark.slow  # flies a few episodes of a few rows
def test_quick_flies_the_quick_rows_with_sane_figures_and_leaves_the_readme(tmp_path: Path) -> None:
    readme = README.read_text()
    assert main(["results", "--quick", "--out", str(tmp_path)]) == 0
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["quick"] and README.read_text() == readme
    assert set(results["rows"]) == set(PLAN.quick.rows)
    for name, record in results["rows"].items():
        metric = next(r.metric for r in PLAN.rows if r.name == name)
        for e in [*record["policies"].values(), *record["baselines"].values()]:
            assert all(math.isfinite(e[k]) for k in ("value", "low", "high")), (name, e)
            assert e["low"] <= e["value"] <= e["high"], (name, e)
            if metric != "mean_return":
                assert 0.0 <= e["low"] and e["high"] <= 1.0, (name, e)
    md = (tmp_path / "results.md").read_text()
    assert "Quick run" in md and all(r.what in md for r in PLAN.rows)
