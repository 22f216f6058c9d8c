"""The compute ceiling's FLOP count, against the textbook count."""

from __future__ import annotations

from deploy.bench.compute_ceiling import compute_ceiling, ddpg_update_matmuls


def test_the_flop_count_is_the_hand_worked_one():
    """Batch 64, nets 3 -> 256 -> 256 -> 1: every product of a layer costs 2 * 64 * fan_in * fan_out."""
    batch, h = 64, 256
    actor = [2 * batch * f for f in (3 * h, h * h, h * 1)]
    critic = [2 * batch * f for f in (4 * h, h * h, h * 1)]
    want = (
        sum(actor) + sum(critic)  # the targets' forward passes
        + sum(critic) * 2 + sum(critic[1:])  # critic step: forward, weight grads, inner input grads
        + sum(actor) * 2 + sum(actor[1:])  # actor step through the actor
        + sum(critic) * 2  # and through the fixed critic: forward, input grads down to the action
    )  # fmt: skip
    assert sum(mm.flops for mm in ddpg_update_matmuls(3, 1, (h, h), batch)) == want


def test_the_ceiling_is_the_measured_rate_over_the_flops():
    matmuls = ddpg_update_matmuls(3, 1, (8,), 4)
    ceiling = compute_ceiling(matmuls, reps=2)
    assert ceiling.flops_per_update == sum(mm.flops for mm in matmuls)
    assert ceiling.gflops_per_s > 0
    assert ceiling.updates_per_s == ceiling.gflops_per_s * 1e9 / ceiling.flops_per_update
