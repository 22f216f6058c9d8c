"""The learner's speed options in a config: ``learner.torch_threads`` (a number, or ``auto``: the cores the
sim actors leave the learner) and ``agent.compile``."""

from __future__ import annotations

import os

import pytest

from deploy.config_loader import ConfigError, load_config


@pytest.fixture
def eight_cores(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(8)), raising=False)


def test_auto_leaves_one_core_per_sim_actor(eight_cores: None) -> None:
    cfg = load_config("pendulum", ["learner.torch_threads=auto", "actors.num_actors=3"])
    assert cfg.sim_actor_count() == 3
    assert cfg.learner.threads(cfg.sim_actor_count()) == 5
    assert cfg.learner.threads(0) == 8  # a local run: its actors step in the learner's thread
    assert cfg.learner.threads(20) == 1  # never none


def test_a_number_is_kept_whatever_the_actors(eight_cores: None) -> None:
    cfg = load_config("pendulum", ["learner.torch_threads=3"])
    assert cfg.learner.threads(0) == cfg.learner.threads(7) == 3


@pytest.mark.parametrize(
    ("value", "shown"), [("0", "0"), ("many", "'many'"), ("true", "True"), ("2.5", "2.5")]
)
def test_a_bad_thread_count_is_one_line_naming_the_field(value: str, shown: str) -> None:
    with pytest.raises(ConfigError) as err:
        load_config("pendulum", [f"learner.torch_threads={value}"])
    assert str(err.value).endswith(
        f"pendulum.yaml: learner.torch_threads: a number of threads >= 1, or auto; got {shown}"
    )


def test_agent_compile_is_a_boolean_named_on_one_line() -> None:
    assert load_config("pendulum", ["agent.compile=true"]).agent.compile is True
    assert load_config("pendulum").agent.compile is False  # off unless asked for
    with pytest.raises(ConfigError) as err:
        load_config("pendulum", ["agent.compile=sometimes"])
    assert str(err.value).endswith(
        "pendulum.yaml: agent.compile: Input should be a valid boolean, unable to interpret input"
    )
