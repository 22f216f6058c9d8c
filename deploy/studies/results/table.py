"""Judge each row's goal on its interval and render the results table (markdown), and the README block."""

from __future__ import annotations

from deploy.studies.results.plan import Goal, Plan, Row
from deploy.studies.results.stats import Estimate, across_seeds

BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"
BASELINE_NAMES = {
    "random": "random",
    "best_fixed_throttle": "best fixed throttle",
    "attitude_pd": "attitude PD",
    "straight": "straight",
    "full_rudder": "full rudder",
    "steer_to_target": "steer to target",
}


def threshold(goal: Goal, baselines: dict[str, Estimate]) -> Estimate:
    """The goal's threshold at the baselines' figures, and its range over their intervals."""
    lo = hi = mid = goal.at_least
    for name, w in goal.weights.items():
        b = baselines[name]
        mid += w * b.value
        lo += w * (b.low if w > 0 else b.high)
        hi += w * (b.high if w > 0 else b.low)
    return Estimate(mid, lo, hi)


def verdict(ours: Estimate, bar: Estimate) -> str:
    """``met`` if the lower bound clears the threshold's top, ``missed`` if the upper bound is below its
    bottom, else ``not resolved``."""
    if ours.low >= bar.high:
        return "met"
    if ours.high < bar.low:
        return "missed"
    return "not resolved"


def row_verdict(row: Row, record: dict) -> tuple[str, Estimate] | None:
    """The row's verdict (every training seed met: met; every one missed: missed) and threshold."""
    if row.goal is None:
        return None
    bar = threshold(row.goal, {k: Estimate(**v) for k, v in record["baselines"].items()})
    seen = {verdict(_est(p), bar) for p in record["policies"].values()}
    return (seen.pop() if len(seen) == 1 else "not resolved"), bar


def _est(d: dict) -> Estimate:
    return Estimate(d["value"], d["low"], d["high"])


def fmt(e: Estimate, metric: str) -> str:
    """``96.5 % (93.0-98.3)`` for a rate, ``152.0 (133.5 to 170.5)`` for a mean return (two decimals
    below 10)."""
    if metric == "mean_return":
        d = 2 if max(abs(e.value), abs(e.low), abs(e.high)) < 10 else 1
        return f"{e.value:.{d}f} ({e.low:.{d}f} to {e.high:.{d}f})"
    return f"{100 * e.value:.1f} % ({100 * e.low:.1f}-{100 * e.high:.1f})"


def _ours(row: Row, record: dict) -> tuple[str, str]:
    """The figure cell and the training-seed cell."""
    policies = record["policies"]
    if len(policies) < 3:
        seeds = ", ".join(str(p["training_seed"]) for p in policies.values())
        figures = "; ".join(fmt(_est(p), row.metric) for p in policies.values())
        return f"**{figures}**", f"{len(policies)} (seed {seeds}): not a headline"
    s = across_seeds([p["value"] for p in policies.values()])
    spread = fmt(Estimate(s.mean, s.low, s.high), row.metric).replace("(", "(range ")
    each = ", ".join(f"seed {p['training_seed']} {fmt(_est(p), row.metric)}" for p in policies.values())
    return f"**{spread}**: {each}", f"{s.seeds}: mean and range"


def _baselines(row: Row, record: dict) -> str:
    cells = []
    for name, b in record["baselines"].items():
        label = BASELINE_NAMES[name]
        if name == "best_fixed_throttle":
            label += f" ({record['best_throttle_us']:.0f} us)"
        cells.append(f"{label} {fmt(_est(b), row.metric)}")
    return "; ".join(cells)


def _draw(row: Row, record: dict) -> str:
    if row.test.seed is None:
        return f"{record['episodes']} (fixed suite)"
    return f"{record['episodes']}, seed {row.test.seed}"


def render_row(row: Row, record: dict | None) -> str:
    """One markdown table line."""
    goal = row.goal.text if row.goal else "none"
    if record is None:
        return f"| {row.what} | {row.cast} | not flown yet | | {goal} | | {row.sb3} |"
    ours, seeds = _ours(row, record)
    judged = row_verdict(row, record)
    if judged is not None and row.goal is not None:  # a verdict needs a goal; this narrows it for mypy
        word, bar = judged
        goal += f": **{word}** (bar {fmt(bar, row.metric)})" if row.goal.weights else f": **{word}**"
    cells = [row.what, row.cast, _draw(row, record), ours, seeds, goal, _baselines(row, record), row.sb3]
    return "| " + " | ".join(cells) + " |"


def render(plan: Plan, results: dict) -> str:
    """The results table of ``results`` (the JSON ``run_results`` writes), every planned row."""
    head = (
        f"{plan.statement} Intervals are 95 %: Wilson for rates, a percentile bootstrap (seed "
        f"{plan.bootstrap_seed}) for mean returns. A goal is met only if the lower bound clears it "
        "(with a baseline in it, the top of its interval), missed if the upper bound is below it, else not "
        "resolved. Baselines fly the same test episodes; the best fixed throttle is the best of "
        f"{', '.join(f'{t:.0f}' for t in plan.throttles_us)} us on them."
        + (
            " **Quick run: a few episodes of a few rows, a smoke test, not results.**"
            if results["quick"]
            else ""
        )
    )
    lines = [
        head,
        "",
        "| task (test draw) | cast | episodes, test seed | ours, 95 % CI | training seeds | goal: judged on "
        "the interval | baselines, same episodes, 95 % CI | SB3 TD3 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    lines += [render_row(r, results["rows"].get(r.name)) for r in plan.rows]
    seconds = sum(record["seconds"] for record in results["rows"].values())
    lines += ["", f"Flying these rows took {seconds / 60:.1f} min of wall time (the sum over the rows)."]
    return "\n".join(lines) + "\n"


def replace_block(text: str, markdown: str) -> str:
    """``text`` with what lies between the results markers replaced by ``markdown``."""
    start, end = text.index(BEGIN) + len(BEGIN), text.index(END)
    return text[:start] + "\n" + markdown + text[end:]


def readme_block(text: str) -> str:
    """What lies between the results markers of ``text``."""
    return text[text.index(BEGIN) + len(BEGIN) : text.index(END)].removeprefix("\n")
