"""Record a reference controller in a task's sim env as ``source="demo"`` transitions, into a spool folder
that a run's ``demos:`` stores in its replay (the sim counterpart of ``tether rig record``).

    python -m deploy.studies.record_demos --config mav_string_climb_20hz --controller attitude-pd \\
        --pd-height 2.0 --episodes 64 --out runs/demos/climb20

The transitions are chunked with the config's ``agent.gamma`` and ``agent.n_step``, as a sim actor's are.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from actors.chunker import TransitionChunker
from actors.loop import ActingLoop
from actors.noise import ActionNoise, NoiseConfig
from actors.rollout import Policy
from deploy.config_loader import load_config
from distributed.config import TaskConfig
from envs.factory import make_vector_env
from envs.mav.baselines import AttitudePD, ThrottleHold
from envs.mav.config import MavConfig
from hardware_actor.demo import DEMO
from hardware_actor.spool import TransitionSpool

# name -> controller for the task's MAV config and the PD's height reference (m)
CONTROLLERS: dict[str, Callable[[MavConfig, float], Policy]] = {
    "attitude-pd": lambda cfg, z_ref: AttitudePD(z_ref, cfg),
    "throttle-1750": lambda cfg, _: ThrottleHold(1750.0, cfg),
}


class _Scripted:
    """A controller in the shape of a policy (``act`` plus a weight ``version`` of 0)."""

    version = 0

    def __init__(self, controller: Policy) -> None:
        self.controller = controller

    def act(self, obs: NDArray[np.floating]) -> NDArray[np.floating]:
        """The controller's action for each row of ``obs``."""
        return self.controller.act(obs)


def record(task: TaskConfig, controller: Policy, *, episodes: int, out: Path, seed: int = 0) -> int:
    """Run ``episodes`` episodes (one per parallel env, noise-free) and spool them; returns transitions."""
    env = make_vector_env(task.env.id, episodes, **task.env.kwargs)
    obs_dim, act_dim = env.single_observation_space.shape[0], env.single_action_space.shape[0]
    chunker = TransitionChunker(
        episodes, obs_dim, act_dim, gamma=task.agent.gamma, n_step=task.agent.n_step,
        chunk_size=task.actors.chunk_size, source=DEMO, actor_id=f"demo-{task.task_name}",
    )  # fmt: skip
    finished = np.zeros(episodes, bool)

    def note_ends(
        *step: object,
    ) -> None:  # the loop's logger: (obs, action, reward, terminated, truncated, ...)
        finished[:] |= np.asarray(step[3]) | np.asarray(step[4])

    rng = np.random.default_rng(seed)
    noise = ActionNoise(NoiseConfig(kind="none"), episodes, act_dim, rng)
    loop = ActingLoop(env, _Scripted(controller), noise, chunker, warmup_steps=0, rng=rng, logger=note_ends)
    spool = TransitionSpool(out, DEMO)
    rows = 0
    try:
        loop.reset(seed=seed)
        while not finished.all():
            for batch in loop.step():
                spool.append(batch)
                rows += len(batch)
        for batch in chunker.flush():
            spool.append(batch)
            rows += len(batch)
    finally:
        spool.close()
        env.close()
    return rows


def main() -> None:
    """Record ``--episodes`` episodes of ``--controller`` on the config's first task."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", required=True, help="YAML file or a name in deploy/configs/")
    p.add_argument("--controller", choices=sorted(CONTROLLERS), default="attitude-pd")
    p.add_argument("--pd-height", type=float, default=1.3, help="the attitude PD's height reference, m")
    p.add_argument("--episodes", type=int, default=64)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    task = load_config(args.config).all_tasks()[0]
    if not task.env.id.startswith("tether/MAV-"):
        p.error(f"the controllers fly the MAV; {args.config} trains {task.env.id}")
    mav = MavConfig.model_validate(task.env.kwargs.get("config", {}))
    controller = CONTROLLERS[args.controller](mav, args.pd_height)
    rows = record(task, controller, episodes=args.episodes, out=args.out, seed=args.seed)
    print(f"recorded {args.episodes} episodes, {rows} demo transitions in {args.out}")


if __name__ == "__main__":
    main()
