"""DDPG (Lillicrap et al. 2016) and TD3 (Fujimoto et al. 2018): one ``update`` per sampled batch.

Optionally with a distributional critic (C51, ``agent.critic_atoms``; with TD3's twin, the one whose
next-state mean is lower gives the target distribution, as in FastTD3).

Optionally with one critic head per reward objective (the ship thesis' multi-objective critic): the heads
are combined by the objective weights into the synthetic value the actor maximises.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from learner.batch import PolicyWeights, SampleBatch
from learner.config import AgentConfig
from learner.distributional import cross_entropy, project
from learner.networks import PolicyNet, QNet
from learner.staging import BatchTensors, StagingBuffer

PARTS = ("actor", "critics", "actor_target", "critics_target", "actor_opt", "critic_opt")


@dataclass(frozen=True)
class UpdateResult:
    """What one update reports: scalar metrics and ``|TD error|`` per sample (for priorities)."""

    critic_loss: float
    actor_loss: float | None
    mean_q: float
    td_abs: NDArray[np.float32]
    actor_due: bool = False  # on the actor's schedule, past the warm-up: the step a split learner owes


def soft_update_(target: nn.Module, online: nn.Module, tau: float) -> None:
    """Polyak averaging in place: ``theta_target <- tau * theta + (1 - tau) * theta_target``."""
    targets: list[torch.Tensor] = list(target.parameters())
    onlines: list[torch.Tensor] = list(online.parameters())
    if len(targets) != len(onlines):
        raise ValueError(f"target has {len(targets)} parameters, online {len(onlines)}")
    with torch.no_grad():
        torch._foreach_lerp_(targets, onlines, tau)  # one fused call for every parameter


def td_target(
    reward: torch.Tensor, discount: torch.Tensor, terminated: torch.Tensor, next_q: torch.Tensor
) -> torch.Tensor:
    """``y = r + discount * (1 - terminated) * Q'(s', mu'(s'))``: bootstrap unless the episode terminated.

    A time-limit truncation is not a termination, so it bootstraps.
    """
    return reward + discount * (1.0 - terminated) * next_q


def _require_cpp_compiler() -> None:
    """Raise ``ValueError`` (one line) unless torch's CPU inductor finds the C++ compiler it builds with."""
    from torch._inductor import cpp_builder, exc

    try:
        cpp_builder.get_cpp_compiler()
    except exc.InvalidCxxCompiler:
        raise ValueError(
            "agent.compile: torch.compile on the CPU needs a C++ compiler (g++, or one named by CXX) and "
            "none was found: install one or set agent.compile=false"
        ) from None


class DDPGLearner:
    """Owns the actor, the critic(s), their targets and optimisers."""

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        cfg: AgentConfig,
        seed: int = 0,
        reward_weights: Sequence[float] | None = None,
    ) -> None:
        torch.manual_seed(seed)
        self.cfg, self.obs_dim, self.act_dim = cfg, obs_dim, act_dim
        self.device = torch.device(cfg.device)
        weights = [1.0] if reward_weights is None else list(reward_weights)
        self.reward_weights = torch.tensor(weights, dtype=torch.float32, device=self.device)
        n_critics = 2 if cfg.algo == "td3" else 1
        # a distributional critic's outputs are its atoms' logits; a mean critic's, one value per objective
        self.atoms = None
        if cfg.critic_atoms is not None:
            if len(weights) != 1:
                raise ValueError(f"critic_atoms: a distributional critic has 1 objective, not {len(weights)}")
            self.atoms = torch.linspace(cfg.v_min, cfg.v_max, cfg.critic_atoms, device=self.device)
        heads = len(weights) if cfg.critic_atoms is None else cfg.critic_atoms
        self.actor = PolicyNet(obs_dim, act_dim, cfg.actor_hidden).to(self.device)
        self.critics = nn.ModuleList(
            QNet(obs_dim, act_dim, cfg.critic_hidden, cfg.critic_action_layer, heads=heads)
            for _ in range(n_critics)
        ).to(self.device)
        self.actor_target = copy.deepcopy(self.actor)  # hard copy at start
        self.critics_target = copy.deepcopy(self.critics)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=cfg.actor_lr, fused=True)
        self.critic_opt = torch.optim.Adam(
            self.critics.parameters(), lr=cfg.critic_lr, weight_decay=cfg.critic_weight_decay, fused=True
        )
        self._staging = StagingBuffer(self.device)
        # torch.compile traces the losses' forward and backward; the NaN check and the fused Adam step
        # stay outside the graph (a loss is checked before its gradient is applied). Static shapes: a run
        # has one batch size, and each other size gets its own graph
        if cfg.compile and self.device.type == "cpu":
            _require_cpp_compiler()
        self._critic_loss_fn = torch.compile(self._critic_loss, dynamic=False, disable=not cfg.compile)
        self._actor_loss_fn = torch.compile(self._actor_loss, dynamic=False, disable=not cfg.compile)
        self.updates = 0
        self.version = 0

    def update(self, batch: SampleBatch, *, actor: bool = True) -> UpdateResult:
        """One critic step on the TD target and (every ``policy_delay`` for TD3, after the first
        ``critic_warmup_updates``) one actor step; the targets follow on the actor's schedule.
        ``actor=False`` leaves the actor's step to another learner (the PQL split): the result's
        ``actor_due`` says when one is owed, and :meth:`actor_update` takes it there.

        With objective heads every quantity is per head ``(B, H)`` and ``w`` (``reward_weights``) combines
        them into the value the actor maximises; one head with ``w = [1]`` is plain DDPG/TD3.
        Raises ``FloatingPointError`` if a loss is NaN/Inf, before the bad gradient is applied.
        """
        cfg = self.cfg
        t = self._staging.load(batch)
        noise = torch.randn_like(t.action) if cfg.algo == "td3" else None  # drawn eagerly: one RNG stream
        critic_loss, td_abs, mean_q = self._critic_loss_fn(t, noise)
        self._step(self.critic_opt, critic_loss, self.critics, "critic")

        actor_loss = None
        self.updates += 1
        on_schedule = cfg.algo == "ddpg" or self.updates % cfg.policy_delay == 0
        due = on_schedule and self.updates > cfg.critic_warmup_updates
        if on_schedule:
            if due and actor:
                actor_loss = self._actor_step(t.obs)
            soft_update_(self.actor_target, self.actor, cfg.tau)
            soft_update_(self.critics_target, self.critics, cfg.tau)
        td = td_abs.numpy().astype(np.float32)
        return UpdateResult(critic_loss.item(), actor_loss, mean_q.item(), td, due)

    def actor_update(self, obs: NDArray[np.float32]) -> float:
        """One actor step on ``obs`` against the critic this learner holds (the policy half of a split
        learner); its loss. Raises ``FloatingPointError`` if the loss is NaN/Inf, before the step."""
        obs_t = torch.as_tensor(np.array(obs, np.float32), device=self.device)  # a copy: Ray's are read-only
        return self._actor_step(obs_t)

    def _actor_step(self, obs: torch.Tensor) -> float:
        loss = self._actor_loss_fn(obs)
        self._step(self.actor_opt, loss, self.actor, "actor")
        return loss.item()

    def _value(self, out: torch.Tensor) -> torch.Tensor:
        """A critic's output as its value per objective ``(B, H)``: the mean of its atoms (C51), or itself."""
        return out if self.atoms is None else (torch.softmax(out, 1) @ self.atoms)[:, None]

    def _critic_loss(
        self, t: BatchTensors, noise: torch.Tensor | None
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """The (importance-weighted) critic loss, ``|TD error|`` per sample and the first critic's mean Q."""
        cfg, w_obj = self.cfg, self.reward_weights
        with torch.no_grad():
            next_act = self.actor_target(t.next_obs)
            if noise is not None:  # TD3's target policy smoothing
                smoothing = (noise * cfg.target_noise).clamp(-cfg.target_noise_clip, cfg.target_noise_clip)
                next_act = (next_act + smoothing).clamp(-1, 1)
            next_out = torch.stack([c(t.next_obs, next_act) for c in self.critics_target])  # (C, B, H)
            next_qs = torch.stack([self._value(o) for o in next_out])  # (C, B, objectives)
            pick = (next_qs @ w_obj).argmin(0)[None, :, None]  # the pessimistic twin (TD3); the only (DDPG)
            dist = None
            if self.atoms is None:
                next_q = next_qs.take_along_dim(pick, 0)[0]  # (B, H) of each row's pick
                y = td_target(t.reward, t.discount[:, None], t.terminated[:, None], next_q)
            else:  # the picked twin's return distribution, bootstrapped and projected onto the atoms
                probs = torch.softmax(next_out.take_along_dim(pick, 0)[0], 1)
                dist = project(probs, t.reward[:, 0], t.discount * (1.0 - t.terminated), self.atoms)
                y = (dist @ self.atoms)[:, None]
        outs = [c(t.obs, t.action) for c in self.critics]
        if dist is None:
            critic_loss = sum((t.weights * ((q - y) ** 2).sum(1)).mean() for q in outs)  # (B, H)
        else:
            critic_loss = sum((t.weights * cross_entropy(dist, out)).mean() for out in outs)
        q0 = self._value(outs[0])
        td_abs = ((q0 - y) @ w_obj).abs().detach().cpu()
        return critic_loss, td_abs, (q0 @ w_obj).mean().detach()

    def _actor_loss(self, obs: torch.Tensor) -> torch.Tensor:
        """The deterministic policy gradient's loss: minus the first critic's weighted value of ``mu(s)``.

        The critic enters with detached weights: its backward pass is to the action only, not to weight
        gradients that the next critic step would discard.
        """
        critic = self.critics[0]
        frozen = {name: p.detach() for name, p in critic.named_parameters()}
        out = torch.func.functional_call(critic, frozen, (obs, self.actor(obs)))
        return -(self._value(out) @ self.reward_weights).mean()

    def _step(self, opt: torch.optim.Optimizer, loss: torch.Tensor, module: nn.Module, name: str) -> None:
        if not torch.isfinite(loss):
            raise FloatingPointError(f"{name} loss is {loss.item()} at update {self.updates}; stopping")
        opt.zero_grad(set_to_none=True)
        loss.backward()
        if self.cfg.grad_clip_norm is not None:
            nn.utils.clip_grad_norm_(module.parameters(), self.cfg.grad_clip_norm)
        opt.step()

    def policy_weights(self) -> PolicyWeights:
        """The actor's current weights at the current version; raises if any weight is not finite."""
        params = {k: v.detach().cpu().numpy().copy() for k, v in self.actor.state_dict().items()}
        weights = PolicyWeights(self.version, params)
        weights.check_finite()
        return weights

    def publish(self) -> PolicyWeights:
        """Bump the version and return the actor's weights; non-finite weights raise and bump nothing."""
        self.version += 1
        try:
            return self.policy_weights()
        except FloatingPointError:
            self.version -= 1
            raise

    def check_finite(self) -> None:
        """Raise ``FloatingPointError`` naming the first network parameter that is NaN/Inf."""
        for net_name, net in (("actor", self.actor), ("critic", self.critics)):
            for name, p in net.named_parameters():
                if not torch.isfinite(p).all():
                    raise FloatingPointError(
                        f"{net_name} parameter {name!r} is not finite at update {self.updates}"
                    )

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume: networks, targets, optimisers, counters (tensors and ints only)."""
        return {**self.parts_state(*PARTS), "updates": self.updates, "version": self.version}

    def flat_weights(self, net: str) -> NDArray[np.float32]:
        """The parameters of ``net`` (``actor`` or ``critics``) as one vector: what the halves of a split
        learner send each other (one buffer is the cheapest thing to serialise)."""
        module: nn.Module = getattr(self, net)
        return nn.utils.parameters_to_vector(module.parameters()).detach().cpu().numpy()

    def load_flat_weights(self, net: str, vector: NDArray[np.float32]) -> None:
        """Copy a :meth:`flat_weights` vector into ``net``'s parameters; ``ValueError`` if it does not fit."""
        params = list(getattr(self, net).parameters())
        want = sum(p.numel() for p in params)
        if vector.shape != (want,):
            raise ValueError(f"{net} has {want} parameters; the vector has shape {vector.shape}")
        flat = torch.tensor(vector, device=self.device)  # a copy (Ray's is read-only); copy_ casts its dtype
        chunks = [c.view_as(p) for c, p in zip(flat.split([p.numel() for p in params]), params, strict=True)]
        with torch.no_grad():
            torch._foreach_copy_(params, chunks)

    def parts_state(self, *parts: str) -> dict[str, Any]:
        """The state of the named :data:`PARTS` (what the halves of a split learner exchange)."""
        unknown = set(parts) - set(PARTS)
        if unknown:
            raise KeyError(f"no learner part {sorted(unknown)}; the parts are {', '.join(PARTS)}")
        return {part: getattr(self, part).state_dict() for part in parts}

    def load_parts(self, state: dict[str, Any]) -> None:
        """Load the :data:`PARTS` that ``state`` names (a :meth:`parts_state`). The optimisers keep their
        moments but take this learner's configured learning rates and weight decay (Adam's state would
        bring the saved ones: ``--init-from`` with a new ``agent.actor_lr`` would silently train at the
        old rate)."""
        for part in PARTS:
            if part in state:
                getattr(self, part).load_state_dict(state[part])
        for group in self.actor_opt.param_groups:
            group["lr"], group["fused"] = self.cfg.actor_lr, True
        for group in self.critic_opt.param_groups:
            group["lr"], group["weight_decay"] = self.cfg.critic_lr, self.cfg.critic_weight_decay
            group["fused"] = True  # a checkpoint from before the fused step would bring its own flag

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`state_dict` returned (every part and the counters)."""
        missing = [part for part in (*PARTS, "updates", "version") if part not in state]
        if missing:
            raise KeyError(f"learner state has no {', '.join(missing)}")
        self.load_parts(state)
        self.updates = int(state["updates"])
        self.version = int(state["version"])
