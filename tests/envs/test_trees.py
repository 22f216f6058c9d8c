"""The deep merge of config trees: mappings merge key by key, any other value replaces."""

from __future__ import annotations

from envs.trees import merge_trees


def test_mappings_merge_and_the_override_wins():
    base = {"agent": {"tau": 0.1, "gamma": 0.9, "noise": {"sigma": 0.2}}, "run": {"seed": 1}}
    assert merge_trees(base, {"agent": {"tau": 0.2, "noise": {"theta": 0.1}}}) == {
        "agent": {"tau": 0.2, "gamma": 0.9, "noise": {"sigma": 0.2, "theta": 0.1}},
        "run": {"seed": 1},
    }
    assert base == {"agent": {"tau": 0.1, "gamma": 0.9, "noise": {"sigma": 0.2}}, "run": {"seed": 1}}


def test_lists_scalars_and_none_replace_and_a_mapping_replaces_a_scalar():
    merged = merge_trees(
        {"hidden": [1, 2, 3], "noise": "ou", "x": {"a": 1}}, {"hidden": [4], "noise": {"k": 1}, "new": 2}
    )
    assert merged == {"hidden": [4], "noise": {"k": 1}, "x": {"a": 1}, "new": 2}
    assert merge_trees({"x": {"a": 1}}, {"x": None}) == {"x": None}
    assert merge_trees({"x": None}, {"x": {"a": 1}}) == {"x": {"a": 1}}
