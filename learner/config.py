"""Typed hyperparameters of one agent (validated: unknown keys and bad values are rejected by name)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator


class AgentConfig(BaseModel):
    """DDPG (Lillicrap et al. 2016) with TD3 (Fujimoto et al. 2018) as an option."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    algo: Literal["ddpg", "td3"] = "ddpg"
    actor_hidden: tuple[int, ...] = Field((400, 300), min_length=1)
    critic_hidden: tuple[int, ...] = Field((400, 300), min_length=1)
    critic_action_layer: int = Field(1, ge=0, description="hidden layer the action enters (0 = input)")
    actor_lr: float = Field(1e-4, gt=0)
    critic_lr: float = Field(1e-3, gt=0)
    critic_weight_decay: float = Field(0.0, ge=0)
    gamma: float = Field(0.99, gt=0, le=1)
    tau: float = Field(1e-3, gt=0, le=1)
    batch_size: int = Field(64, ge=1)
    n_step: int = Field(1, ge=1)
    grad_clip_norm: float | None = Field(None, gt=0)
    policy_delay: int = Field(2, ge=1, description="TD3: actor/target update every k critic updates")
    critic_warmup_updates: int = Field(
        0,
        ge=0,
        description="no actor step in the first N updates (a fine-tune: the critic fits the new data first)",
    )
    target_noise: float = Field(0.2, ge=0, description="TD3: std of target policy smoothing noise")
    target_noise_clip: float = Field(0.5, ge=0)
    multi_objective: bool = Field(
        False, description="one critic head per objective of the env's info['reward_vector'] (ship docking)"
    )
    critic_atoms: int | None = Field(
        None,
        ge=2,
        description="a distributional critic (C51, Bellemare et al. 2017, as in FastTD3): this many atoms "
        "on [v_min, v_max]; None: the critic regresses the mean",
    )
    v_min: float = Field(-100.0, description="critic_atoms: the lowest return the critic can represent")
    v_max: float = Field(100.0, description="critic_atoms: the highest return the critic can represent")
    device: str = "cpu"
    compile: bool = Field(
        False,
        description="torch.compile the critic and actor losses with their backward passes (CPU: needs a "
        "C++ compiler; the first update of each batch size compiles for seconds)",
    )

    @model_validator(mode="after")
    def _distributional(self) -> AgentConfig:
        if self.critic_atoms is not None and self.v_min >= self.v_max:
            raise ValueError(f"critic_atoms: v_min ({self.v_min:g}) must be below v_max ({self.v_max:g})")
        if self.critic_atoms is not None and self.multi_objective:
            raise ValueError(
                "critic_atoms: a distributional critic has one objective; set multi_objective=false"
            )
        return self
