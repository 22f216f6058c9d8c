"""The printed tables of ``tether bench core`` and ``tether bench learner``: one row per figure."""

from __future__ import annotations

from typing import Any

COLUMNS = ("figure", "Ray / tether", "in-process / SB3", "ratio", "goal", "met")


def _n(x: float) -> str:
    return f"{x:,.0f}"


def _goal(section: dict[str, Any], prefix: str = "", sign: str = ">=") -> tuple[str, str]:
    return f"{sign}{section[prefix + 'goal']}x", "yes" if section[prefix + "goal_met"] else "NO"


def _replay_rows(r: dict[str, Any]) -> list[tuple[str, ...]]:
    return [
        (
            f"replay insert rows/s ({r['insert_chunk']}-row calls, {r['calls_in_flight']} in flight)",
            _n(r["insert_ray_per_s"]),
            _n(r["insert_local_per_s"]),
            f"{r['insert_ratio']:.2f}x",
            "-",
            "-",
        ),
        (
            f"replay sample rows/s ({r['sample_batch']}-row batches, {r['sample_prefetch']} per round trip)",
            _n(r["sample_ray_per_s"]),
            _n(r["sample_local_per_s"]),
            f"{r['sample_ratio']:.2f}x",
            *_goal(r, "sample_"),
        ),
        (
            f"  one {r['sample_batch']}-row sample per call, {r['calls_in_flight']} in flight",
            _n(r["sample_single_call_per_s"]),
            _n(r["sample_local_per_s"]),
            f"{r['sample_single_call_per_s'] / r['sample_local_per_s']:.2f}x",
            "-",
            "-",
        ),
        ("  Ray round trip floor, ms/call (pipelined ping)", f"{r['call_floor_ms']:.2f}", "", "", "", ""),
    ]


def _learner_rows(r: dict[str, Any]) -> list[tuple[str, ...]]:
    hidden = "-".join(map(str, r["hidden"]))
    compiled = ", compiled" if r["compile"] else ""
    return [
        (
            f"learner updates/s ({hidden}{compiled}, batch {r['batch']}, 1 shard, ReplayClient)",
            _n(r["updates_ray_per_s"]),
            _n(r["updates_local_per_s"]),
            f"{r['ratio']:.2f}x",
            *_goal(r),
        )
    ]


def _acting_rows(r: dict[str, Any]) -> list[tuple[str, ...]]:
    rows: list[tuple[str, ...]] = []
    for env_id, e in r.items():
        for k, key in ((1, "ray_1_actor_per_s"), (2, "ray_2_actors_per_s")):
            label = f"env steps/s {env_id} ({e['envs_per_actor']} envs/actor), {k} sim actor{'s' * (k > 1)}"
            ratio = e[key] / e["local_per_s"]
            rows.append((label, _n(e[key]), _n(e["local_per_s"]), f"{ratio:.2f}x", "-", "-"))
    return rows


def _memory_rows(r: dict[str, Any]) -> list[tuple[str, ...]]:
    mb = 1e6
    label = f"replay memory, {r['rows']:,} MAV rows, MB (ring / RSS growth vs raw)"
    ours = f"{r['ring_bytes'] / mb:.1f} / {r['rss_growth_bytes'] / mb:.1f}"
    ratio = f"{r['ring_ratio']:.2f}x / {r['rss_ratio']:.2f}x"
    return [(label, ours, f"raw {r['raw_bytes'] / mb:.1f}", ratio, *_goal(r, sign="<="))]


def _learning_rows(r: dict[str, Any]) -> list[tuple[str, ...]]:
    if "skipped" in r:
        return [("Pendulum wall-clock to eval >= -200", "skipped", r["skipped"], "", "", "")]

    def cell(side: dict[str, Any]) -> str:
        if not side["reached"]:
            best = side["best_eval_return"]
            if best is None:
                return "not reached (no eval)"
            return (
                f"not reached in {r['cap_s']:.0f} s ({side['last_eval_env_steps']:,} steps, best {best:.0f})"
            )
        return f"{side['wall_s']:.0f} s ({side['env_steps']:,} steps)"

    ratio = "-" if r["ratio"] is None else f"{'<=' if r['ratio_is_upper_bound'] else ''}{r['ratio']:.2f}x"
    every = f"{r['eval_episodes']} eps every {r['eval_every_s']:.0f} s"
    label = f"Pendulum wall-clock to eval >= {r['threshold']:.0f} ({every})"
    return [(label, cell(r["tether"]), cell(r["sb3"]), ratio, *_goal(r, sign="<="))]


def _header(name: str, m: dict[str, Any]) -> str:
    return (
        f"tether bench {name}{' --quick' if m['quick'] else ''}: {m['cpus']} CPU cores shared with other "
        f"processes (load average {m['load_avg']:.1f} at start), torch {m['torch']}, ray {m['ray']}"
    )


def _aligned(header: str, columns: tuple[str, ...], rows: list[tuple[str, ...]]) -> str:
    widths = [max(len(row[i]) for row in (columns, *rows)) for i in range(len(columns))]
    lines = [header, ""]
    for row in (columns, tuple("-" * w for w in widths), *rows):
        cells = [row[0].ljust(widths[0]), *(c.rjust(w) for c, w in zip(row[1:], widths[1:], strict=True))]
        lines.append("  ".join(cells))
    return "\n".join(lines)


def format_table(result: dict[str, Any]) -> str:
    """The whole result as an aligned text table under a one-line header about the machine."""
    rows = [
        *_replay_rows(result["replay"]),
        *_learner_rows(result["learner"]),
        *_acting_rows(result["acting"]),
        *_memory_rows(result["memory"]),
        *_learning_rows(result["pendulum"]),
    ]
    return _aligned(_header("core", result["machine"]), COLUMNS, rows)


LEARNER_COLUMNS = ("updates/s at batch", "plain eager", "ours eager", "ours compiled", "ceiling",
                   "eager/ceil", "compiled/ceil", "goal", "met")  # fmt: skip


REMOTE_COLUMNS = ("figure", "Ray replay", "in-process replay", "ratio", "goal", "met")


def _speed_row(r: dict[str, Any]) -> tuple[str, ...]:
    goal = ("-", "-") if r["goal"] is None else (f">={r['goal']}x", "yes" if r["goal_met"] else "NO")
    work = f"{r['mflops_per_update']:.0f} MFLOP/update, matmuls at {r['gflops_per_s']:.1f} GFLOP/s"
    label = f"{r['batch']} ({work})"
    rates = (_n(r[k]) for k in ("plain_per_s", "eager_per_s", "compiled_per_s", "ceiling_per_s"))
    return (label, *rates, f"{r['eager_ratio']:.2f}x", f"{r['compiled_ratio']:.2f}x", *goal)


def format_learner_table(result: dict[str, Any]) -> str:
    """``tether bench learner``: one row per batch size, then the remote-replay rows (ours vs in-process)."""
    m = result["machine"]
    header = f"{_header('learner', m)}, {m['torch_threads']} torch thread(s)"
    speed = _aligned(header, LEARNER_COLUMNS, [_speed_row(r) for r in result["batches"]])
    remote_rows = [row for r in result["remote"] for row in _learner_rows(r)]
    never_waits = _aligned("the learner never waits:", REMOTE_COLUMNS, remote_rows)
    split_rows = [_split_row(r) for r in result["split"]]
    split = _aligned("the PQL split (learner.split):", SPLIT_COLUMNS, split_rows)
    return f"{speed}\n\n{never_waits}\n\n{split}"


SPLIT_COLUMNS = ("updates/s, both sampling 1 Ray shard", "one learner", "split", "split/one")


def _split_row(r: dict[str, Any]) -> tuple[str, ...]:
    hidden = "-".join(map(str, r["hidden"]))
    label = f"{r['algo'].upper()} {hidden}, batch {r['batch']}, exchange_every {r['exchange_every']}"
    return (label, _n(r["single_per_s"]), _n(r["split_per_s"]), f"{r['ratio']:.2f}x")
