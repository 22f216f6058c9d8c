"""The default layout: MAV scene in 3-D, ship map in 2-D, each logged env's series, the learner panel."""

from __future__ import annotations

import rerun.blueprint as rrb


def scene_kind(env_id: str) -> str:
    """``mav``, ``ship`` or ``generic`` from an env id (``tether/MAV-...``, ``tether/Ship-...``)."""
    name = env_id.split("/")[-1]
    return "mav" if name.startswith("MAV-") else "ship" if name.startswith("Ship-") else "generic"


def make_blueprint(actors: dict[str, str], env_indices: tuple[int, ...]) -> rrb.Blueprint:
    """Views for ``actors`` (actor id -> scene kind) whose envs ``env_indices`` are logged."""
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
    learner = rrb.TimeSeriesView(origin="/learner", name="learner")
    right = rrb.Vertical(rrb.Tabs(*series), learner) if series else learner
    left = rrb.Vertical(*scenes) if scenes else rrb.TextDocumentView(origin="/", name="no scene")
    return rrb.Blueprint(rrb.Horizontal(left, right, column_shares=[3, 2]), collapse_panels=True)
