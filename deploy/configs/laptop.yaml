# The README's main job (`make train`): TD3 on the container ship's path planning for 15 minutes on a local
# Ray (2 sim actors of 16 ships, one learner), the shipped path-planning recipe (ship_path_planning_bonus:
# 256-256, 3-step returns, the +100 arrival bonus) from scratch. Every evaluation flies the 300-target
# validation suite and picks RUN_DIR/best; at the end the shipped policy flies the same suite, and both
# figures are printed. The README says what this reached here. It records for `tether view RUN_DIR [--web]`
# (the trained recipes do not). The ship thesis' own DDPG set-up is ship_path_planning_thesis.yaml.
extends: ship_path_planning_bonus
eval_scenarios: envs/ship/suites/ship_random_val300.json
compare_with: deploy/policies/Ship-PathPlanning-v0
run:
  max_env_steps: null
  max_seconds: 900
  eval_every_s: 90
  progress_bar: true
rerun:
  mode: save
