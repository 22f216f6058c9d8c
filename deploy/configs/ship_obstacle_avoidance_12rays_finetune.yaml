# Ship obstacle avoidance, fine-tuning (issue 7): ship_obstacle_avoidance_12rays.yaml started from that
# run's best/ (`tether train --init-from CHECKPOINT`, empty replay, no random warm-up), with a third of
# the learning rates and half the exploration noise, evaluated on the 300-layout validation suite every
# 300 s (100 layouts cannot tell 94 % from 96 % apart). Everything else as the 12-ray config.
extends: ship_obstacle_avoidance_12rays
eval_scenarios: envs/ship/suites/ship_layouts_val300.json   # picks best/ (validation, seed 123)
agent:
  actor_lr: 1.0e-4                 # the recorded run ship_oa12ft asked for these, but trained at its
  critic_lr: 1.0e-4                # checkpoint's 3e-4 (an --init-from bug, fixed since): they now apply
actors:
  warmup_steps: 0
  noise: {sigma: 0.1}
run:
  eval_every_s: 300
  eval_episodes: 20             # unused: eval_scenarios flies the 300 validation layouts
