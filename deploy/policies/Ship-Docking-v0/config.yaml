# Ship docking (issue 7): reach a berth (within 100 m of the middle of a pier slot) among generated quay
# and pier layouts, with the goal errors, the ship's motion and the range sensors observed. Reaching the
# berth ends the episode with a bonus of 100 (the env default); contact costs 50 and ends it too.
# 5 s control period, 120-step episodes (600 s); goal Gaussian sigma 250 m as in path planning.
# Twelve range sensors, one every 30 deg (as ship_obstacle_avoidance_12rays.yaml, where they lifted
# validation from 91 to 94+ within 11 min); best/ is picked on the 100-layout piers validation suite.
env:
  id: tether/Ship-Docking-v0
  kwargs:
    max_episode_steps: 120          # 600 s at 5 s per step
    ship:
      control_period_s: 5.0
    goal:
      covariance_m2: [[62500.0, 0.0], [0.0, 62500.0]]
      direction_weight: 0.5
    obstacles:
      range_m: 1500.0               # as obstacle avoidance: see a pier before it is too late to turn
      sensors:
        - {name: front, x_m: 87.5, y_m: 0, angle_deg: 0.0}
        - {name: front_r30, x_m: 87.5, y_m: 0, angle_deg: 30.0}
        - {name: front_l30, x_m: 87.5, y_m: 0, angle_deg: -30.0}
        - {name: front_r60, x_m: 87.5, y_m: 0, angle_deg: 60.0}
        - {name: front_l60, x_m: 87.5, y_m: 0, angle_deg: -60.0}
        - {name: right, x_m: 0, y_m: 12.7, angle_deg: 90.0}
        - {name: left, x_m: 0, y_m: -12.7, angle_deg: -90.0}
        - {name: back_r120, x_m: -87.5, y_m: 0, angle_deg: 120.0}
        - {name: back_l120, x_m: -87.5, y_m: 0, angle_deg: -120.0}
        - {name: back_r150, x_m: -87.5, y_m: 0, angle_deg: 150.0}
        - {name: back_l150, x_m: -87.5, y_m: 0, angle_deg: -150.0}
        - {name: back, x_m: -87.5, y_m: 0, angle_deg: 180.0}
      sigma_m: 60.0
      contact_penalty: 50.0
eval_scenarios: envs/ship/suites/ship_piers_val100.json   # picks best/ (validation, seed 123)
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
  max_env_steps: 2000000
  eval_every_s: 120
  eval_episodes: 20
  checkpoint_every_s: 120
  best_by: success
  progress_bar: false
rerun:
  mode: "off"
