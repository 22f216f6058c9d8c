# Ship docking (ship_docking.yaml) with twelve range sensors, one every 30 deg (as
# ship_obstacle_avoidance_12rays.yaml, where they lifted validation from 91 to 94+ within 11 min); best/
# is picked on the 100-layout piers validation suite.
extends: [ship_docking, ship_12rays]
eval_scenarios: envs/ship/suites/ship_piers_val100.json   # picks best/ (validation, seed 123)
run:
  max_env_steps: 2000000
  eval_every_s: 120
