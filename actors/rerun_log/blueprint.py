"""The default layout: the task's scene large (the MAV in 3-D, the ship map in 2-D), each logged env's
series on tabs, and the learner's scalars grouped on tabs of their own."""

from __future__ import annotations

import rerun.blueprint as rrb

# what each learner tab shows, under learner/<task>/ (see distributed/rerun_learner.py)
LEARNER_GROUPS = {
    "losses": ("critic_loss", "actor_loss", "td_error", "mean_q"),
    "evaluation": ("eval_return",),
    "replay": ("replay_size/**", "sample_share/**"),
    "policy lag": ("policy_lag/**",),
    "versions": ("version", "updates"),
}
THROUGHPUT = ("updates_per_s", "env_steps_per_s")  # under learner/, for the whole run


def scene_kind(env_id: str) -> str:
    """``mav``, ``ship`` or ``generic`` from an env id (``tether/MAV-...``, ``tether/Ship-...``)."""
    name = env_id.split("/")[-1]
    return "mav" if name.startswith("MAV-") else "ship" if name.startswith("Ship-") else "generic"


def learner_tabs(tasks: tuple[str, ...]) -> rrb.Tabs:
    """One tab per group of each task's learner scalars, and one for the run's throughput."""
    views = [
        rrb.TimeSeriesView(
            origin=f"/learner/{task}", contents=[f"$origin/{p}" for p in paths], name=f"{task}: {group}"
        )
        for task in tasks
        for group, paths in LEARNER_GROUPS.items()
    ]
    throughput = [f"$origin/{p}" for p in THROUGHPUT]
    views.append(rrb.TimeSeriesView(origin="/learner", contents=throughput, name="throughput"))
    return rrb.Tabs(*views, name="learner")


def make_blueprint(
    actors: dict[str, str], env_indices: tuple[int, ...], tasks: tuple[str, ...]
) -> rrb.Blueprint:
    """Views for ``actors`` (actor id -> scene kind) whose envs ``env_indices`` are logged, and for the
    learners of ``tasks``. A run without a scene (a Gymnasium env) gives its series the whole width."""
    kinds = set(actors.values())
    scenes: list[rrb.View] = []
    if "mav" in kinds:
        scenes.append(rrb.Spatial3DView(origin="/actors", name="MAV scene (sim and rig)"))
    if "ship" in kinds:
        scenes.append(rrb.Spatial2DView(origin="/actors", name="ship map (east right, north up)"))
    series = [
        rrb.TimeSeriesView(origin=f"/actors/{actor}/env-{k}/series", name=f"{actor} env-{k}")
        for actor in actors
        for k in env_indices
    ]
    learner = learner_tabs(tasks)
    right = rrb.Vertical(rrb.Tabs(*series), learner) if series else learner
    if not scenes:
        return rrb.Blueprint(right, collapse_panels=True)
    left = rrb.Vertical(*scenes)
    return rrb.Blueprint(rrb.Horizontal(left, right, column_shares=[7, 3]), collapse_panels=True)
