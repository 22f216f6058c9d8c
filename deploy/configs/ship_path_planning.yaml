# Ship path planning (issue 7): TD3 with 3-step returns on a 5 s control period, so that one
# 900 s episode (the random suite's time limit) is 180 decisions and gamma 0.99 spans ~500 s.
# Targets 500-3000 m from random starts at any heading; tighter goal Gaussian (250 m) than the thesis'
# 500 m so that passing within 100 m is worth more than passing at 300 m.
env:
  id: tether/Ship-PathPlanning-v0
  kwargs:
    max_episode_steps: 180          # 900 s at 5 s per step
    ship:
      control_period_s: 5.0
    goal:
      covariance_m2: [[62500.0, 0.0], [0.0, 62500.0]]
      direction_weight: 0.5
      target_distance_m: [500.0, 3000.0]
agent:
  algo: td3
  actor_hidden: [256, 256]
  critic_hidden: [256, 256]
  critic_action_layer: 0
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  tau: 0.005
  gamma: 0.99
  batch_size: 128
  n_step: 3
actors:
  num_actors: 2
  envs_per_actor: 16
  chunk_size: 64
  warmup_steps: 3000
  noise: {kind: gaussian, sigma: 0.2}
replay:
  capacity: 300000
  min_size: 5000
  samples_per_insert: 128         # = batch_size: one update per env step
  samples_per_insert_buffer: 20000
learner:
  publish_every: 50
run:
  seed: 0
  max_env_steps: 1000000
  eval_every_s: 60
  eval_episodes: 20
  checkpoint_every_s: 120
  progress_bar: false
rerun:
  mode: "off"
