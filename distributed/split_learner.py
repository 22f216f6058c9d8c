"""The PQL split (Li et al., ICML 2023): a learner's actor steps run in a Ray actor of their own, beside
the critic steps in the learner loop's process, so that the two run on two cores at once::

    learner loop (critic half)                        PolicyHalf (a Ray actor)
    update(batch, actor=False); an actor step due: keep its obs
    every exchange_every of them: obs + critics -----> one actor step per obs batch
    the loop's actor (target policy, published) <----- the actor's weights

Weights travel as one flat vector per network. At most ``MAX_IN_FLIGHT`` groups are in flight: a
slower actor half holds the critic half back rather than falling behind, so the split takes the same
actor steps as one learner, on weights up to a few groups old. A process that dies is started again
from the loop's learner (its actor as last exchanged, its optimiser as last synced): the steps in
flight are lost, nothing is corrupted.
"""

from __future__ import annotations

import logging
from collections import deque
from typing import Any

import numpy as np
import ray
from numpy.typing import NDArray
from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

from learner.ddpg import DDPGLearner
from learner.policy_half import PolicyHalf

log = logging.getLogger("distributed.run")
MAX_IN_FLIGHT = 2  # calls (groups of exchange_every steps): one running, one queued behind it
LOST = (ray.exceptions.RayActorError, ray.exceptions.GetTimeoutError)  # the process, not the step


RemotePolicyHalf = ray.remote(PolicyHalf)


class SplitPolicySteps:
    """The critic half's handle on its :class:`PolicyHalf` (a :class:`learner.ports.PolicySteps`)."""

    def __init__(self, learner: DDPGLearner, exchange_every: int, threads: int, timeout_s: float) -> None:
        self.learner, self.every, self.threads, self.timeout_s = learner, exchange_every, threads, timeout_s
        self.sent = 0  # actor steps sent (lost ones included)
        self._queued: list[NDArray[np.float32]] = []
        self.taken = 0  # actor steps the policy half had taken at the last sync
        self.restarts = 0
        self._in_flight: deque[Any] = deque()
        self._launch()

    def _launch(self) -> None:
        here = NodeAffinitySchedulingStrategy(ray.get_runtime_context().get_node_id(), soft=True)
        lrn = self.learner
        self.half: Any = RemotePolicyHalf.options(num_cpus=0, scheduling_strategy=here).remote(
            lrn.obs_dim, lrn.act_dim, lrn.cfg, lrn.reward_weights.tolist(), lrn.state_dict(), self.threads
        )

    def step(self, obs: NDArray[np.float32]) -> float | None:
        """Queue one actor step on ``obs``; every ``exchange_every`` steps send them, with the critics, in
        one call. The loss of the newest call that has finished, if any. Waits while
        :data:`MAX_IN_FLIGHT` calls are in flight."""
        self._queued.append(obs)
        if len(self._queued) < self.every:
            return None
        self._send()
        loss = None
        while self._in_flight and (
            len(self._in_flight) > MAX_IN_FLIGHT or ray.wait([self._in_flight[0]], timeout=0)[0]
        ):
            loss = self._take(self._in_flight.popleft())
        return loss

    def _send(self) -> None:
        self.sent += len(self._queued)
        obs, self._queued = np.stack(self._queued), []
        self._in_flight.append(self.half.take_steps.remote(obs, self.learner.flat_weights("critics")))

    def _take(self, ref: Any) -> float | None:
        """A finished call's last loss; the actor it sent back goes into the learner. ``FloatingPointError``
        if the actor half's loss was not finite; a lost process is started again (``None``)."""
        try:
            loss, actor = ray.get(ref, timeout=self.timeout_s)
        except ray.exceptions.RayTaskError as e:
            if isinstance(e.cause, FloatingPointError):
                raise FloatingPointError(f"policy half: {e.cause}") from None
            raise
        except LOST as e:
            self._relaunch(e)
            return None
        self.learner.load_flat_weights("actor", actor)
        return float(loss)

    def sync(self) -> None:
        """Send the queued steps, wait for those in flight, then load the actor and its optimiser into the
        learner."""
        if self._queued:
            self._send()
        while self._in_flight:
            self._take(self._in_flight.popleft())
        try:
            taken, state = ray.get(self.half.state.remote(), timeout=self.timeout_s)
        except LOST as e:
            self._relaunch(e)
            return
        self.learner.load_parts(state)
        self.taken = taken

    def _relaunch(self, e: BaseException) -> None:
        log.warning(
            "the policy half did not answer (%s): starting it again from the actor last exchanged",
            type(e).__name__,
        )
        self._in_flight.clear()
        self._queued = []
        ray.kill(self.half)
        self.restarts += 1
        self._launch()

    def close(self) -> None:
        """Stop the policy half's process."""
        self._in_flight.clear()
        ray.kill(self.half)
