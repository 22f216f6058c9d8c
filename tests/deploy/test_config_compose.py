"""Configs that ``extends`` others: the deep merge, the lookup of bases, cycles and missing bases refused on
one line naming the file, the size limits held on the merged result, and the shipped recipes' merged
values."""

from __future__ import annotations

import pytest
import yaml

from deploy.cli import main
from deploy.config_loader import CONFIG_DIR, MAX_CONFIG_FILES, ConfigError, load_config


def _write(folder, name: str, text: str):
    path = folder / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


# --- extends ----------------------------------------------------------------------------------------------


def test_a_config_extends_a_base_in_its_base_folder_and_overrides_it(tmp_path):
    _write(tmp_path / "base", "learner", "agent: {tau: 0.01, gamma: 0.9, actor_hidden: [8, 8, 8]}\n")
    path = _write(
        tmp_path, "run", "extends: learner\nenv: {id: Pendulum-v1}\nagent: {actor_hidden: [4], tau: 0.02}\n"
    )
    cfg = load_config(path)
    assert (cfg.agent.tau, cfg.agent.gamma, cfg.agent.actor_hidden) == (0.02, 0.9, (4,))


def test_a_list_of_bases_applies_in_order_then_the_file(tmp_path):
    _write(tmp_path, "a", "agent: {tau: 0.01, gamma: 0.9}\nrun: {seed: 1}\n")
    _write(tmp_path, "b", "agent: {tau: 0.02}\nrun: {seed: 2}\n")
    path = _write(tmp_path, "top", "extends: [a, b]\nrun: {seed: 3}\n")
    cfg = load_config(path)
    assert (cfg.agent.tau, cfg.agent.gamma, cfg.run.seed) == (0.02, 0.9, 3)


def test_extends_of_extends_and_a_shipped_recipe_as_a_base(tmp_path):
    _write(tmp_path, "mid", "extends: ship_obstacle_avoidance_12rays\nrun: {eval_every_s: 7}\n")
    path = _write(tmp_path, "top", "extends: mid.yaml\nactors: {noise: {sigma: 0.05}}\n")
    cfg, shipped = load_config(path), load_config("ship_obstacle_avoidance_12rays")
    assert (cfg.run.eval_every_s, cfg.actors.noise.sigma, cfg.actors.noise.kind) == (7, 0.05, "gaussian")
    assert cfg.env == shipped.env and cfg.agent == shipped.agent


def test_set_overrides_apply_over_the_merged_config(tmp_path):
    _write(tmp_path, "a", "agent: {tau: 0.01, gamma: 0.9}\n")
    path = _write(tmp_path, "top", "extends: a\n")
    assert load_config(path, ["agent.tau=0.3"]).agent.tau == 0.3


@pytest.mark.parametrize(
    ("files", "message"),
    [
        ({"top": "extends: top\n"}, "{top}: extends 'top': a cycle (top.yaml -> top.yaml)"),
        (
            {"top": "extends: a\n", "a": "extends: b\n", "b": "extends: [a]\n"},
            "{b}: extends 'a': a cycle (a.yaml -> b.yaml -> a.yaml)",
        ),
        (
            {"top": "extends: [missing_base]\n"},
            "{top}: extends 'missing_base': no such config (next to it, in deploy/configs/ or their base/)",
        ),
        ({"top": "extends: {a: 1}\n"}, "{top}: extends: expected a config name or a list of names"),
        ({"top": "extends: [a, 3]\n", "a": ""}, "{top}: extends: expected a config name or a list of names"),
        ({"top": "extends: a\n", "a": "- 1\n"}, "{a}: the top level must be a mapping"),
        ({"top": "extends: a\n", "a": "env: [1\n"}, "{a}: not valid YAML"),
    ],
    ids=["self", "loop", "missing", "mapping", "number", "list-base", "bad-yaml"],
)
def test_bad_extends_is_one_cli_line_naming_the_file(tmp_path, capsys, files, message):
    paths = {name: _write(tmp_path, name, text) for name, text in files.items()}
    code = main(["train", "--config", str(paths["top"]), "--run-dir", str(tmp_path / "run")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("tether: error: " + message.format(**paths))
    assert not (tmp_path / "run").exists()


def test_a_diamond_is_no_cycle_but_the_files_read_are_bounded(tmp_path):
    _write(tmp_path, "d", "agent: {tau: 0.01}\n")
    _write(tmp_path, "b", "extends: d\n")
    _write(tmp_path, "c", "extends: d\n")
    assert load_config(_write(tmp_path, "top", "extends: [b, c]\n")).agent.tau == 0.01
    path = _write(tmp_path, "wide", f"extends: [{', '.join(['d'] * MAX_CONFIG_FILES)}]\n")
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert str(err.value) == f"{tmp_path / 'd.yaml'}: extends reads more than {MAX_CONFIG_FILES} config files"


def test_the_merged_result_is_held_to_the_size_limits(tmp_path):
    # each file is within 1,000,000 characters, the two together are not
    _write(tmp_path, "a", f"env: {{kwargs: {{a: {'x' * 600_000}}}}}\n")
    path = _write(tmp_path, "top", f"extends: a\nenv: {{kwargs: {{b: {'y' * 600_000}}}}}\n")
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert str(err.value) == (
        f"{path}: env.kwargs: the document expands to more than 1,000,000 characters of text"
        " (with what it extends)"
    )


def test_an_error_in_a_base_names_the_base_and_the_field(tmp_path):
    _write(tmp_path, "a", "agent: {tau: .nan}\n")
    path = _write(tmp_path, "top", "extends: a\n")
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert str(err.value) == f"{path}: agent.tau: Input should be a finite number"


# --- the shipped recipes ----------------------------------------------------------------------------------


def test_no_base_shares_a_name_with_a_recipe():
    bases = {p.stem for p in (CONFIG_DIR / "base").glob("*.yaml")}
    assert bases and not bases & {p.stem for p in CONFIG_DIR.glob("*.yaml")}


def test_every_base_is_extended_by_some_config():
    extended = set()
    for path in CONFIG_DIR.rglob("*.yaml"):
        names = yaml.safe_load(path.read_text()).get("extends", [])
        extended |= {names} if isinstance(names, str) else set(names)
    assert {p.stem for p in (CONFIG_DIR / "base").glob("*.yaml")} <= extended


@pytest.mark.parametrize(
    ("name", "fields"),
    [
        (
            "ship_path_planning_thesis",
            {"agent.actor_hidden": (400, 300), "agent.tau": 1e-3, "actors.noise.theta": 0.15},
        ),
        (
            "laptop",
            {
                "agent.algo": "td3",
                "env.kwargs.goal.success_bonus": 100.0,
                "eval_scenarios": "envs/ship/suites/ship_random_val300.json",
                "compare_with": "deploy/policies/Ship-PathPlanning-v0",
                "run.max_seconds": 900,
                "run.max_env_steps": None,
                "run.best_by": "success",
                "rerun.mode": "save",
            },
        ),
        ("ship_docking_multiobjective", {"agent.multi_objective": True, "replay.capacity": 300_000}),
        ("mav_string_climb_5hz", {"agent.algo": "td3", "agent.batch_size": 256, "agent.gamma": 0.98}),
        ("mav_free_flight", {"agent.gamma": 0.995, "run.best_by": "survival", "actors.warmup_steps": 5000}),
        ("mav_cylinder_climb", {"actors.warmup_steps": 0, "run.eval_every_s": 120, "agent.n_step": 3}),
        (
            "mav_sim_real_5hz",
            {
                "agent.gamma": 0.98,
                "actors.num_actors": 1,
                "replay.samples_per_insert": 1024,
                "rig.time_scale": 3,
            },
        ),
        ("mav_string_climb_td3", {"agent.algo": "td3", "agent.actor_hidden": (512, 256, 128), "run.seed": 0}),
        (
            "mav_sim_real",
            {"agent.actor_hidden": (512, 256, 128), "actors.envs_per_actor": 8, "rig.emulate": True},
        ),
        ("ship_path_planning", {"agent.batch_size": 128, "env.kwargs.max_episode_steps": 180}),
        (
            "ship_path_planning_bonus",
            {"env.kwargs.goal.success_bonus": 100.0, "env.kwargs.goal.direction_weight": 0.5},
        ),
        ("ship_docking", {"env.kwargs.obstacles.range_m": 1500.0, "env.kwargs.ship.control_period_s": 5.0}),
        ("ship_obstacle_avoidance_6rays", {"run.best_by": "survival", "run.max_env_steps": 1_000_000}),
        ("ship_obstacle_avoidance_12rays_finetune", {"agent.actor_lr": 1e-4, "actors.noise.sigma": 0.1}),
        (
            "ship_obstacle_avoidance_12rays_memory",
            {"env.kwargs.frame_stack": 4, "run.max_env_steps": 2_000_000},
        ),
    ],
)
def test_a_recipe_merges_to_its_values(name, fields):
    tree = load_config(name).model_dump()
    for dotted, expected in fields.items():
        value = tree
        for part in dotted.split("."):
            value = value[part]
        assert value == expected, (name, dotted)


@pytest.mark.parametrize(
    ("name", "rays"),
    [
        ("ship_obstacle_avoidance", None),
        ("ship_obstacle_avoidance_6rays", 6),
        ("ship_obstacle_avoidance_12rays", 12),
        ("ship_docking_12rays", 12),
        ("ship_obstacle_avoidance_24rays", 24),
    ],
)
def test_a_sensor_list_replaces_the_one_it_extends(name, rays):
    sensors = load_config(name).env.kwargs["obstacles"].get("sensors")
    assert (None if sensors is None else len(sensors)) == rays
    assert sensors is None or sensors[0]["name"] == "front"
