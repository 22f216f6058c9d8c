# Ship obstacle avoidance (ship_obstacle_avoidance.yaml) with twelve range sensors, one every 30 deg
# (base/ship_12rays.yaml). With six (the thesis' four plus a bow pair at +-45 deg) the misses were pier
# fields met at an angle and random segments that the rays saw late, between the rays.
extends: [ship_obstacle_avoidance, ship_12rays]
eval_scenarios: envs/ship/suites/ship_layouts_val100.json   # picks best/ (validation, seed 123)
run:
  max_env_steps: 2000000
  eval_every_s: 120
  eval_episodes: 20             # unused: eval_scenarios flies the 100 validation layouts
