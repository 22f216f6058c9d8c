"""The compute ceiling's FLOP count, against the textbook count."""

from __future__ import annotations

from deploy.bench.compute_ceiling import compute_ceiling, ddpg_update_matmuls


def test_the_flop_count_is_the_textbook_one():
    """64-row batch, 3 -> 256 -> 256 -> 1 nets: actor 2 forward + 1 backward, critic 3 forward + 2 backward,
    a backward pass costing two forward ones."""
    batch, obs, act, h = 64, 3, 1, 256
    forward_actor = 2 * batch * (obs * h + h * h + h * act)
    forward_critic = 2 * batch * ((obs + act) * h + h * h + h)
    want = (2 + 2 * 1) * forward_actor + (3 + 2 * 2) * forward_critic
    assert sum(mm.flops for mm in ddpg_update_matmuls(obs, act, (h, h), batch)) == want


def test_the_ceiling_is_the_measured_rate_over_the_flops():
    matmuls = ddpg_update_matmuls(3, 1, (8,), 4)
    ceiling = compute_ceiling(matmuls, reps=2)
    assert ceiling.flops_per_update == sum(mm.flops for mm in matmuls)
    assert ceiling.gflops_per_s > 0
    assert ceiling.updates_per_s == ceiling.gflops_per_s * 1e9 / ceiling.flops_per_update
