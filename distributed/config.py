"""The typed configuration of a run. Unknown keys and wrong types are rejected with the field named."""

from __future__ import annotations

import math
import os
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator
from pydantic_core import PydanticCustomError

from actors.noise import NoiseConfig
from actors.rerun_log.config import RerunConfig
from distributed.replay_config import ReplayConfig
from distributed.rig_config import RigConfig
from learner.config import AgentConfig

RAY_MIN_OBJECT_STORE_MB = 75  # ray._private.ray_constants.OBJECT_STORE_MINIMUM_MEMORY_BYTES / 1024**2


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _non_finite_at(tree: Any) -> str | None:
    """The dotted path of the first inf or NaN in a tree of dicts and lists, or None."""
    stack: list[tuple[tuple[Any, ...], Any]] = [((), tree)]
    walked: set[int] = set()
    while stack:
        path, node = stack.pop()
        if isinstance(node, float) and not math.isfinite(node):
            return ".".join(str(p) for p in path)
        if isinstance(node, dict | list | tuple) and id(node) not in walked:
            walked.add(id(node))
            items = node.items() if isinstance(node, dict) else enumerate(node)
            stack.extend(((*path, k), v) for k, v in reversed(list(items)))
    return None


class EnvConfig(_Strict):
    """Which Gymnasium env (any Box env id) and the keyword arguments passed to it."""

    id: str = "Pendulum-v1"
    kwargs: dict[str, Any] = Field(default_factory=dict)

    @field_validator("kwargs")
    @classmethod
    def _finite(cls, value: dict[str, Any]) -> dict[str, Any]:
        """The run's config.json and checkpoint write inf and NaN as null: a resumed run would differ."""
        where = _non_finite_at(value)
        if where is not None:
            message = "{where}: Input should be a finite number (config.json cannot hold inf or NaN)"
            raise PydanticCustomError("finite_number", message, {"where": where})
        return value


class ActorConfig(_Strict):
    """The sim actors of one task."""

    num_actors: int = Field(2, ge=0)
    envs_per_actor: int = Field(8, ge=1, description="copies stepped together in one batched env")
    chunk_size: int = Field(64, ge=1, description="transitions per insert call")
    warmup_steps: int = Field(
        1000, ge=0, description="uniform-random actions for this many env steps per actor"
    )
    noise: NoiseConfig = NoiseConfig()
    max_inflight_inserts: int = Field(4, ge=1)
    weight_poll_s: float = Field(0.05, ge=0, description="ask for newer weights at most this often")
    cpus_per_actor: float = Field(0.5, ge=0)


class TaskConfig(_Strict):
    """One task of a run: its env, its agent, its actors. Each task has its own table, agent and weights."""

    name: str | None = None
    env: EnvConfig = EnvConfig()
    agent: AgentConfig = AgentConfig()
    actors: ActorConfig = ActorConfig()
    demos: list[str] = Field(
        default_factory=list,
        description="folders of source=demo transitions (tether rig record, deploy.studies.record_demos)"
        " stored in this task's replay when the run starts",
    )
    eval_scenarios: str | None = Field(
        None,
        description="ship tasks: a scenario file (tether eval --scenarios) that the run's evaluation flies,"
        " one episode per scenario, instead of run.eval_episodes random episodes",
    )
    compare_with: str | None = Field(
        None,
        description="a shipped policy (a checkpoint folder) flown on this task's own evaluation when the run "
        "ends, printed beside the run's best",
    )

    @property
    def task_name(self) -> str:
        """``name`` or, by default, the env id without its module and namespace."""
        return self.name or self.env.id.split(":")[-1].split("/")[-1]


class LearnerLoopConfig(_Strict):
    """How the central learner runs."""

    publish_every: int = Field(50, ge=1, description="publish weights every this many updates")
    updates_per_env_step: float | None = Field(
        1.0,
        gt=0,
        description="hold the learner to this many updates per env step (None = as fast as possible)",
    )
    torch_threads: int | Literal["auto"] = Field(
        1,
        description="the learner's torch threads; auto: this machine's cores less one per sim actor process "
        "(at least 1)",
    )
    prefetch_batches: int = Field(4, ge=1, description="batches per replay round trip (one more in flight)")
    split: bool = Field(
        False,
        description="PQL (Li et al. 2023): the actor's steps run in a process of their own (a Ray actor) "
        "beside the critic's steps in this one; they exchange weights every exchange_every actor steps",
    )
    exchange_every: int = Field(16, ge=1, description="learner.split: actor steps between weight exchanges")

    @field_validator("torch_threads", mode="before")
    @classmethod
    def _threads(cls, value: Any) -> Any:
        if value == "auto" or (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
            return value
        raise PydanticCustomError(
            "threads", "a number of threads >= 1, or auto; got {value}", {"value": repr(value)}
        )

    def threads(self, actor_processes: int) -> int:
        """``torch_threads``, with ``auto`` resolved for ``actor_processes`` sim actors on this machine."""
        if self.torch_threads != "auto":
            return self.torch_threads
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
        return max(1, cores - actor_processes)


class RunConfig(_Strict):
    """Limits, intervals and outputs of a run."""

    seed: int = 0
    max_env_steps: int | None = Field(50_000, ge=1)
    max_seconds: float | None = Field(None, gt=0)
    checkpoint_every_s: float = Field(60.0, gt=0)
    eval_every_s: float = Field(30.0, gt=0)
    eval_episodes: int = Field(5, ge=1)
    best_by: Literal["return", "success", "survival"] = Field(
        "return",
        description="what picks RUN_DIR/best: mean eval return, or the eval success rate (envs that "
        "report info['success']) or survival rate (episodes that reach their time limit), ties by return",
    )
    status_every_s: float = Field(2.0, gt=0)
    progress_bar: bool = True
    call_timeout_s: float = Field(30.0, gt=0, description="deadline of every remote call")
    remote_grace_s: float = Field(
        120.0, gt=0, description="how long a remote part (replay, weight store) may fail every call before "
        "the run stops with a checkpoint; shorter outages are retried or skipped and counted",
    )  # fmt: skip

    def limit_reached(self, env_steps: int, seconds: float) -> str | None:
        """Which of ``max_env_steps`` / ``max_seconds`` a run ``seconds`` into it has reached, if one."""
        if self.max_env_steps is not None and env_steps >= self.max_env_steps:
            return f"reached max_env_steps={self.max_env_steps}"
        if self.max_seconds is not None and seconds >= self.max_seconds:
            return f"reached max_seconds={self.max_seconds:g}"
        return None


class ClusterConfig(_Strict):
    """Where the run executes: a local embedded Ray (no address) or an existing cluster."""

    address: str | None = None
    num_cpus: int | None = Field(None, ge=1)
    object_store_mb: int = Field(256, description=f"MB, >= {RAY_MIN_OBJECT_STORE_MB} (Ray's minimum)")
    namespace: str = "tether"
    allow_no_auth: bool = Field(
        False, description="join a cluster although RAY_AUTH_MODE=disabled: only on a trusted test network"
    )

    @field_validator("object_store_mb")
    @classmethod
    def _ray_minimum(cls, value: int) -> int:
        if value < RAY_MIN_OBJECT_STORE_MB:
            raise ValueError(f"Ray needs at least {RAY_MIN_OBJECT_STORE_MB} MB of object store, got {value}")
        return value


class ExperimentConfig(_Strict):
    """A whole run. The top-level ``env``/``agent``/``actors`` are the first task; ``tasks`` adds more."""

    env: EnvConfig = EnvConfig()
    agent: AgentConfig = AgentConfig()
    actors: ActorConfig = ActorConfig()
    demos: list[str] = Field(default_factory=list, description="the first task's demos (see TaskConfig)")
    eval_scenarios: str | None = Field(None, description="the first task's (see TaskConfig)")
    compare_with: str | None = Field(None, description="the first task's (see TaskConfig)")
    tasks: list[TaskConfig] = Field(default_factory=list)
    replay: ReplayConfig = ReplayConfig()
    learner: LearnerLoopConfig = LearnerLoopConfig()
    run: RunConfig = RunConfig()
    cluster: ClusterConfig = ClusterConfig()
    rerun: RerunConfig = RerunConfig()
    rig: RigConfig | None = None

    @model_validator(mode="after")
    def _unique_names(self) -> ExperimentConfig:
        names = [t.task_name for t in self.all_tasks()]
        if len(set(names)) != len(names):
            raise ValueError(f"tasks: task names must be unique, got {names}")
        return self

    def sim_actor_count(self) -> int:
        """How many sim actor processes the run starts, over every task."""
        return sum(task.actors.num_actors for task in self.all_tasks())

    def all_tasks(self) -> list[TaskConfig]:
        """Every task of the run, the top-level one first."""
        first = TaskConfig(
            env=self.env,
            agent=self.agent,
            actors=self.actors,
            demos=self.demos,
            eval_scenarios=self.eval_scenarios,
            compare_with=self.compare_with,
        )
        return [first, *self.tasks]
