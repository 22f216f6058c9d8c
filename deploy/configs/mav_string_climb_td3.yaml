# MAV goal 1 (string climb) under domain randomisation, issue 7's run: the report's networks
# (512-256-128, state and action at the critic's input, tau 0.005) with TD3 in place of DDPG.
extends: mav_string_climb
agent:
  algo: td3
replay:
  samples_per_insert: 32          # a quarter update per env step
run:
  seed: 0
  max_env_steps: 2000000
  eval_episodes: 10
  checkpoint_every_s: 120
  progress_bar: false
rerun:
  mode: "off"
