"""Fly the plan's rows and write ``results.json``, ``results.md`` and the README's results block."""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

from actors.evaluate import EvalResult
from deploy.studies.results.fly import fly_row
from deploy.studies.results.plan import Plan, Row, load_plan
from deploy.studies.results.stats import Estimate, bootstrap_mean, wilson
from deploy.studies.results.table import render, replace_block

OUT = Path(__file__).resolve().parent
QUICK_OUT = Path("runs/results-quick")  # a smoke run never overwrites the committed table
README = Path(__file__).resolve().parents[3] / "README.md"


def estimate(result: EvalResult, metric: str, bootstrap_seed: int) -> Estimate:
    """The figure with its 95 % interval: Wilson for a rate, the bootstrap for a mean return."""
    if metric == "mean_return":
        return bootstrap_mean(result.returns, seed=bootstrap_seed)
    flags = result.success if metric == "success_rate" else result.survived
    assert flags is not None, f"{metric}: the env reports none"
    return wilson(sum(flags), len(flags))


def row_record(row: Row, plan: Plan, episodes: int) -> dict:
    """Fly ``row`` and return what ``results.json`` keeps of it."""
    start = time.monotonic()
    flights = fly_row(row, episodes=episodes, throttles_us=plan.throttles_us)

    def est(result: EvalResult) -> dict:
        return asdict(estimate(result, row.metric, plan.bootstrap_seed))

    return {
        "name": row.name,
        "episodes": len(next(iter(flights.policies.values())).returns),
        "policies": {
            folder: {"training_seed": flights.training_seeds[folder], **est(result)}
            for folder, result in flights.policies.items()
        },
        "baselines": {name: est(result) for name, result in flights.baselines.items()},
        "best_throttle_us": flights.best_throttle_us,
        "seconds": round(time.monotonic() - start, 1),
    }


def run_results(*, quick: bool, out: Path, only: Sequence[str] = ()) -> None:
    """Fly every planned row (``quick``: the quick subset, a few episodes each; ``only``: just these rows,
    keeping every other row as ``out/results.json`` has it), writing ``results.json`` and ``results.md``
    into ``out`` after each row (a cut-short run keeps the rows it flew)."""
    plan = load_plan()
    names = {r.name for r in plan.rows}
    if unknown := set(only) - names:
        raise ValueError(f"--rows: no such rows {sorted(unknown)}; the plan has {sorted(names)}")
    rows = [r for r in plan.rows if r.name in (only or (plan.quick.rows if quick else names))]
    out.mkdir(parents=True, exist_ok=True)
    records = _kept_rows(out / "results.json", quick) if only else {}
    results: dict = {"fixed_on": plan.fixed_on, "quick": quick, "rows": {}}
    for row in rows:
        episodes = plan.quick.episodes if quick and row.test.episodes else row.test.episodes or 0
        record = row_record(row, plan, episodes)
        records[row.name] = record
        results["rows"] = {r.name: records[r.name] for r in plan.rows if r.name in records}  # plan order
        (out / "results.json").write_text(json.dumps(results, indent=1) + "\n")
        (out / "results.md").write_text(render(plan, results))
        print(f"{row.name}: {record['seconds']} s", flush=True)


def _kept_rows(path: Path, quick: bool) -> dict[str, dict]:
    """The rows of the table in ``path`` that ``--rows`` keeps (none if there is no table yet);
    ``ValueError`` naming the file if it is unreadable or of the other kind (quick / full)."""
    if not path.exists():
        return {}
    try:
        kept = json.loads(path.read_text())
        kept_quick, rows = kept["quick"], dict(kept["rows"])
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as e:
        raise ValueError(f"--rows: {path} is not a results table ({type(e).__name__}: {e})") from None
    if kept_quick != quick:
        kind = "not a quick run" if quick else "a quick run"
        raise ValueError(f"--rows: {path} is {kind}; use another --out")
    return rows


def update_readme(markdown: str, readme: Path = README) -> None:
    """Put ``markdown`` between the README's results markers."""
    readme.write_text(replace_block(readme.read_text(), markdown))
