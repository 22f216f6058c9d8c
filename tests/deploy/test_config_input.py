"""Hostile or mistaken config input: non-finite numbers, Ray's object-store minimum, YAML alias bombs and
deep nesting, Python tags. Each is refused before anything starts, as the CLI's one line naming the file
and the field (exit code 2), never as a traceback or a run that fails later."""

from __future__ import annotations

import math
import types
from pathlib import Path
from typing import Annotated, Any, Union, get_args, get_origin

import pytest
from pydantic import BaseModel, ValidationError

from deploy.cli import main
from deploy.config_loader import CONFIG_DIR, ConfigError, load_config
from distributed.config import ExperimentConfig, TaskConfig
from distributed.rig_config import RigConfig
from envs.mav.config import MavConfig
from envs.mav.goals import GoalConfig as MavGoalConfig
from envs.ship.config import GoalConfig, ObstacleConfig, ShipTaskConfig
from envs.ship.scenarios import suite

ROOT = Path(__file__).resolve().parents[2]
BOMB = " (a YAML alias bomb?)"


def _alias_bomb(levels: int, indent: str = "") -> str:
    """A billion-laughs document: ``levels`` lists of nine aliases to the list before (9 ** levels)."""
    lines = [f"{indent}l0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"{indent}l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


def _tether(capsys, *args: str) -> tuple[int, list[str]]:
    """``tether ARGS`` in this process: the exit code and stderr's lines (logging goes elsewhere)."""
    code = main(list(args))
    return code, capsys.readouterr().err.strip().splitlines()


# --- every float field of every config model is finite ----------------------------------------------


def _float_leaves(tp: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """The path of every float a value of type ``tp`` holds: model fields by name, tuple and list items by
    position (the first of a variable-length one), dict values under the key ``sim`` (a replay source)."""
    origin, args = get_origin(tp), get_args(tp)
    if tp is float:
        return [path]
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [p for name, f in tp.model_fields.items() for p in _float_leaves(f.annotation, (*path, name))]
    if origin is Annotated:
        return _float_leaves(args[0], path)
    if origin in (Union, types.UnionType):
        return [p for a in args if a is not type(None) for p in _float_leaves(a, path)]
    if (origin is tuple and args[-1:] == (Ellipsis,)) or origin is list:
        return _float_leaves(args[0], (*path, 0))
    if origin is tuple:
        return [p for i, a in enumerate(args) for p in _float_leaves(a, (*path, i))]
    if origin is dict:
        return _float_leaves(args[1], (*path, "sim"))
    assert "float" not in repr(tp), f"{path}: teach _float_leaves about {tp!r}"
    return []


def _roots() -> dict[str, BaseModel]:
    """A valid instance of every config a user writes: the run (with a rig and a second task), each env's
    kwargs, each MAV goal and a scenario. Optional parts are filled in so that their fields are reached."""
    goals, todo = [], [MavGoalConfig]
    while todo:
        goals.append(todo.pop())
        todo += goals[-1].__subclasses__()
    return {
        "run": ExperimentConfig(rig=RigConfig(), tasks=[TaskConfig(name="second")]),
        "mav": MavConfig(),
        "ship": ShipTaskConfig(goal=GoalConfig(), obstacles=ObstacleConfig(), weights={"sim": 1.0}),
        **{g.__name__: g() for g in goals},
        "scenario": suite("ship-seed")[0].model_copy(update={"obstacles": [(0.0, 0.0, 1.0, 1.0)]}),
    }


ROOTS = _roots()
FLOAT_FIELDS = [(name, path) for name, root in ROOTS.items() for path in _float_leaves(type(root))]


def _thawed(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _thawed(v) for k, v in value.items()}
    return [_thawed(v) for v in value] if isinstance(value, list | tuple) else value


def test_the_float_walk_reaches_every_config_section():
    found = {(name, ".".join(map(str, path))) for name, path in FLOAT_FIELDS}
    some = {("run", "agent.tau"), ("run", "actors.noise.sigma"), ("run", "replay.source_fractions.sim")}
    some |= {("run", "run.call_timeout_s"), ("run", "rerun.flush_every_s"), ("run", "rig.weights_timeout_s")}
    some |= {("run", "rig.noise.dt"), ("run", "tasks.0.agent.actor_lr"), ("mav", "airframe.inertia_kg_m2.2")}
    some |= {
        ("mav", "randomisation.mass_scale.0"),
        ("ship", "goal.covariance_m2.1.1"),
        ("ship", "weights.sim"),
    }
    some |= {("ship", "obstacles.sensors.0.x_m"), ("WaypointGoal", "waypoint_m.2"), ("scenario", "start.u")}
    assert some <= found and len(found) > 250
    for root in ROOTS.values():  # the unchanged instances are valid, so only the planted value is wrong
        type(root).model_validate(root.model_dump())


@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan], ids=["inf", "-inf", "nan"])
@pytest.mark.parametrize(
    ("root", "path"), FLOAT_FIELDS, ids=[f"{n}:{'.'.join(map(str, p))}" for n, p in FLOAT_FIELDS]
)
def test_every_float_field_refuses_inf_and_nan(root, path, bad):
    tree = _thawed(ROOTS[root].model_dump())
    node = tree
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = bad
    with pytest.raises(ValidationError) as err:
        type(ROOTS[root]).model_validate(tree)
    assert [(e["loc"], e["type"]) for e in err.value.errors()] == [(path, "finite_number")]


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("agent: {tau: .inf}\n", "agent.tau: Input should be a finite number"),
        ("run: {call_timeout_s: .inf}\n", "run.call_timeout_s: Input should be a finite number"),
        ("actors: {noise: {sigma: .nan}}\n", "actors.noise.sigma: Input should be a finite number"),
        (
            "replay: {source_fractions: {sim: .nan}}\n",
            "replay.source_fractions.sim: Input should be a finite number",
        ),
        (
            "replay: {source_fractions: {real: .inf}}\n",
            "replay.source_fractions.real: Input should be a finite number",
        ),
        ("rig: {call_timeout_s: .inf}\n", "rig.call_timeout_s: Input should be a finite number"),
        (
            "env: {kwargs: {goal: {waypoint_m: [0, 0, .inf]}}}\n",
            "env.kwargs: goal.waypoint_m.2: Input should be a finite number"
            " (config.json cannot hold inf or NaN)",
        ),
    ],
)
def test_a_non_finite_number_in_a_config_stops_the_run_naming_the_field(tmp_path, capsys, content, message):
    path = tmp_path / "bad.yaml"
    path.write_text(content)
    code, err = _tether(capsys, "train", "--config", str(path), "--run-dir", str(tmp_path / "run"))
    assert (code, err) == (2, [f"tether: error: {path}: {message}"])
    assert not (tmp_path / "run").exists()


def test_a_nan_source_fraction_is_refused_before_any_sample(tmp_path):
    # it used to pass, and then every sample's multinomial raised inside the replay shard
    with pytest.raises(ConfigError, match=r"pendulum\.yaml: replay\.source_fractions\.sim: .*finite number$"):
        load_config("pendulum", ["replay.source_fractions={sim: .nan, real: 0.5}"])
    assert load_config("pendulum", ["replay.source_fractions={sim: 0.5}"]).replay.source_fractions == {
        "sim": 0.5
    }


def test_an_emulated_mav_field_error_is_one_line():
    with pytest.raises(ConfigError) as err:
        load_config("pendulum", ["rig.emulate=true", "rig.emulator_mav={airframe: {mass_kg: .inf}}"])
    assert str(err.value) == (
        f"{CONFIG_DIR / 'pendulum.yaml'}: rig: Value error, rig.emulator_mav: airframe.mass_kg: "
        "Input should be a finite number"
    )


# --- Ray's object store --------------------------------------------------------------------------------


@pytest.mark.parametrize("mb", [0, 64, 74])
def test_an_object_store_below_rays_75_mb_is_refused_saying_so(mb):
    with pytest.raises(ConfigError) as err:
        load_config("pendulum", [f"cluster.object_store_mb={mb}"])
    assert str(err.value).endswith(
        "pendulum.yaml: cluster.object_store_mb: Value error, "
        f"Ray needs at least 75 MB of object store, got {mb}"
    )
    assert load_config("pendulum", ["cluster.object_store_mb=75"]).cluster.object_store_mb == 75


# --- the size and depth of a YAML document -------------------------------------------------------------


def test_a_yaml_alias_bomb_is_refused_before_it_expands(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text("env:\n  id: Pendulum-v1\n  kwargs:\n" + _alias_bomb(9, indent="    "))
    assert len(path.read_bytes()) < 600  # 9 ** 9 = 387 million values once expanded (config.json: GBs)
    with pytest.raises(ConfigError) as err:  # named at l5: counted while walking, long before l9's 387 M
        load_config(path)
    assert str(err.value) == f"{path}: env.kwargs.l5: the document expands to more than 100,000 values{BOMB}"


def test_tether_train_reports_an_alias_bomb_on_one_line(tmp_path, capsys):
    path = tmp_path / "bomb.yaml"
    path.write_text("env:\n  id: Pendulum-v1\n  kwargs:\n" + _alias_bomb(6, indent="    "))  # 531 441 values
    code, err = _tether(capsys, "train", "--config", str(path), "--run-dir", str(tmp_path / "run"))
    assert (code, err) == (
        2,
        [f"tether: error: {path}: env.kwargs.l5: the document expands to more than 100,000 values{BOMB}"],
    )
    assert not (tmp_path / "run").exists()


def test_long_strings_behind_aliases_count_by_their_characters(tmp_path):
    path = tmp_path / "text.yaml"
    path.write_text(f"env:\n  kwargs:\n    s: &s {'x' * 20_000}\n    t: [{', '.join(['*s'] * 100)}]\n")
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert str(err.value) == (
        f"{path}: env.kwargs.t: the document expands to more than 1,000,000 characters of text{BOMB}"
    )


@pytest.mark.parametrize(
    ("yaml_text", "where"),
    [
        ("[" * 10_000 + "]" * 10_000, "env.kwargs.deep.0.0.0... (33 levels)"),  # once a raw RecursionError
        (
            "\n".join(f"{'  ' * i}k{i}:" for i in range(3, 40)) + " 1",
            "env.kwargs.deep.k3.k4.k5... (33 levels)",
        ),
    ],
    ids=["flow", "block"],
)
def test_deep_nesting_is_refused_naming_the_field(tmp_path, capsys, yaml_text, where):
    path = tmp_path / "deep.yaml"
    indented = "\n".join("      " + line for line in yaml_text.splitlines())
    path.write_text(f"env:\n  id: Pendulum-v1\n  kwargs:\n    deep:\n{indented}\n")
    code, err = _tether(capsys, "train", "--config", str(path), "--run-dir", str(tmp_path / "run"))
    assert (code, err) == (2, [f"tether: error: {path}: {where}: nested more than 32 levels deep"])


def test_a_chain_of_aliases_is_as_deep_as_its_expansion(tmp_path):
    # each line is one level deep as written, but every alias nests the previous list one level further
    path = tmp_path / "chain.yaml"
    path.write_text(
        "env:\n  kwargs:\n    a0: &a0 [1]\n" + "".join(f"    a{i}: &a{i} [*a{i - 1}]\n" for i in range(1, 60))
    )
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert str(err.value) == f"{path}: env.kwargs.a29.0: nested more than 32 levels deep"


def test_a_recursive_alias_is_refused(tmp_path):
    path = tmp_path / "loop.yaml"
    path.write_text("env:\n  kwargs: &k {again: *k}\n")
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert (
        str(err.value) == f"{path}: env.kwargs.again: the document contains itself (a recursive YAML alias)"
    )


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (
            "[" * 5000 + "]" * 5000,
            "--set env.kwargs.x.0.0.0.0.0.0... (33 levels): nested more than 32 levels deep",
        ),
        (
            "[" + ", ".join(f"&l{i} [{', '.join([f'*l{i - 1}'] * 9) if i else '1'}]" for i in range(7)) + "]",
            "--set env.kwargs.x.5: the document expands to more than 100,000 values (a YAML alias bomb?)",
        ),
        ("!!python/object/apply:os.system [true]", "cannot parse value (could not determine a constructor"),
    ],
    ids=["deep", "bomb", "python-tag"],
)
def test_set_values_have_the_same_limits(value, message):
    with pytest.raises(ConfigError) as err:
        load_config("pendulum", [f"env.kwargs.x={value}"])
    assert message in str(err.value) and "\n" not in str(err.value) and len(str(err.value)) < 300


def test_a_python_tag_in_a_config_is_refused_on_one_line(tmp_path, capsys):
    path = tmp_path / "tag.yaml"
    path.write_text("env:\n  kwargs: !!python/object/apply:os.system [echo pwned]\n")
    code, err = _tether(capsys, "train", "--config", str(path), "--run-dir", str(tmp_path / "run"))
    assert (code, err) == (
        2,
        [
            f"tether: error: {path}: not valid YAML (could not determine a constructor for the tag "
            "'tag:yaml.org,2002:python/object/apply:os.system' at line 2, column 11)"
        ],
    )


def test_an_unreadable_config_names_the_file(tmp_path):
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(ConfigError, match=r"binary\.yaml: cannot read the file \('utf-8' codec can't decode"):
        load_config(path)


def test_every_shipped_config_fits_the_limits():
    shipped = sorted(CONFIG_DIR.glob("*.yaml")) + sorted((ROOT / "deploy" / "policies").rglob("config.yaml"))
    assert len(shipped) > 20
    for path in shipped:
        assert load_config(path).all_tasks(), path


# --- errors that an env or a scenario file raises once the config has loaded ---------------------------


def test_an_env_config_error_is_one_line_naming_the_config_file(tmp_path, capsys):
    run = tmp_path / "run"
    args = [
        "train",
        "--config",
        "ship_path_planning",
        "--set",
        "env.kwargs.ship.substep_s=-1",
        "--run-dir",
        str(run),
    ]
    code, err = _tether(capsys, *args)
    assert (code, err) == (
        2,
        [
            f"tether: error: {CONFIG_DIR / 'ship_path_planning.yaml'}: ShipTaskConfig: ship.substep_s: "
            "Input should be greater than 0"
        ],
    )
    assert not run.exists()


def test_a_control_period_no_float_can_divide_is_a_config_error(tmp_path, capsys):
    # 1e300 / 1e-300 overflows to inf: the whole-substeps check used to raise a raw OverflowError
    run = tmp_path / "run"
    sets = [
        "--set",
        "env.kwargs.ship.control_period_s=1.0e+300",
        "--set",
        "env.kwargs.ship.substep_s=1.0e-300",
    ]
    code, err = _tether(capsys, "train", "--config", "ship_path_planning", *sets, "--run-dir", str(run))
    assert (code, err) == (
        2,
        [
            f"tether: error: {CONFIG_DIR / 'ship_path_planning.yaml'}: ShipTaskConfig: ship: "
            "Value error, control_period_s must be a whole multiple of substep_s"
        ],
    )


BAD_SCENARIO_FILES = {
    "tag.yaml": "- !!python/object/apply:os.system [echo pwned]\n",
    "bomb.yaml": "- name: x\n  start: {x: 0, y: 0}\n  target: {x: 1, y: 1}\n  extra:\n"
    + _alias_bomb(9, "    "),
    "deep.json": "[" * 10_000 + "]" * 10_000,
    "bad.yaml": "- name: x\n  start: {x: 0, y: 0, speed: 3}\n  target: {x: 1, y: 1}\n",
}
SCENARIO_MESSAGES = {
    "tag.yaml": "not valid YAML (could not determine a constructor for the tag "
    "'tag:yaml.org,2002:python/object/apply:os.system' at line 1, column 3)",
    "bomb.yaml": f"scenario 0: extra.l6: the document expands to more than 1,000,000 values{BOMB}",
    "deep.json": "nested more than 32 levels deep",
    "bad.yaml": "scenario 0 (x): start.speed: unknown key",
}


@pytest.mark.parametrize("name", BAD_SCENARIO_FILES)
def test_tether_eval_scenarios_reports_a_bad_file_on_one_line(tmp_path, capsys, name):
    path = tmp_path / name
    path.write_text(BAD_SCENARIO_FILES[name])
    code, err = _tether(capsys, "eval", "--checkpoint", str(tmp_path / "ckpt"), "--scenarios", str(path))
    assert (code, err) == (2, [f"tether: error: {path}: {SCENARIO_MESSAGES[name]}"])


@pytest.mark.parametrize("name", ["tag.yaml", "bomb.yaml"])
def test_a_runs_eval_scenarios_file_is_checked_before_it_starts(tmp_path, capsys, name):
    path, run = tmp_path / name, tmp_path / "run"
    path.write_text(BAD_SCENARIO_FILES[name])
    code, err = _tether(
        capsys, "train", "--config", "pendulum", "--set", f"eval_scenarios={path}", "--run-dir", str(run)
    )
    assert (code, err) == (
        2,
        [f"tether: error: eval_scenarios: cannot read {path}: {path}: {SCENARIO_MESSAGES[name]}"],
    )
    assert not run.exists()
