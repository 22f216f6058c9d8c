# Ship obstacle avoidance with 12 range sensors and a memory: the policy sees its observation now and
# 15, 30 and 45 s ago (env.kwargs.frame_stack, frame_spacing). Otherwise as
# ship_obstacle_avoidance_12rays.yaml (read its notes). The hypothesis it tests: the 12- and 24-ray misses are
# choices among segments seen earlier and then lost between the rays as the ship turned.
# best/ is picked on the 300-layout validation suite (every 4 min).
extends: ship_obstacle_avoidance_12rays
env:
  kwargs:
    frame_stack: 4                  # the observation now and 15, 30 and 45 s ago
    frame_spacing: 3
eval_scenarios: envs/ship/suites/ship_layouts_val300.json   # picks best/ (validation, seed 123)
run:
  eval_every_s: 240
  eval_episodes: 20             # unused: eval_scenarios flies the 300 validation layouts
