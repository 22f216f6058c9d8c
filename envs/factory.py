"""Build a batched env for any Gymnasium Box env id: the project's native vector envs or a SyncVectorEnv."""

from __future__ import annotations

import importlib
from typing import Any, cast

import gymnasium as gym
from gymnasium.vector import AutoresetMode, VectorEnv


class BoxVectorEnv(VectorEnv):
    """What :func:`make_vector_env` returns: a ``VectorEnv`` whose spaces it checked are ``Box``."""

    single_observation_space: gym.spaces.Box
    single_action_space: gym.spaces.Box


def make_vector_env(env_id: str, num_envs: int, **kwargs: Any) -> BoxVectorEnv:
    """Return ``num_envs`` copies of ``env_id`` as one ``VectorEnv`` with same-step autoreset.

    ``env_id`` may be ``"package.module:EnvId"`` (as in ``gym.make``) for an env registered by that module.
    Envs registered with a native vector entry point (every ``tether/*`` id) get it; any other
    Gymnasium env (e.g. ``Pendulum-v1``) is wrapped in a ``SyncVectorEnv``. Raises ``ValueError`` if the
    id is unknown or its spaces are not ``Box``.
    """
    import envs  # noqa: F401  (registers the tether/* ids)

    if ":" in env_id:  # Gymnasium's "module:EnvId" form: import the module that registers EnvId
        module, _, env_id = env_id.partition(":")
        importlib.import_module(module)
    if env_id not in gym.registry:
        raise ValueError(f"unknown env id {env_id!r} (not registered with gymnasium)")
    spec = gym.registry[env_id]
    if spec.vector_entry_point is not None:
        venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    else:
        venv = gym.make_vec(
            env_id,
            num_envs=num_envs,
            vectorization_mode="sync",
            vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP},
            **kwargs,
        )
    for name, space in (("observation", venv.single_observation_space), ("action", venv.single_action_space)):
        if not isinstance(space, gym.spaces.Box):
            raise ValueError(f"{env_id}: {name} space must be a gymnasium Box, got {type(space).__name__}")
    return cast(BoxVectorEnv, venv)
