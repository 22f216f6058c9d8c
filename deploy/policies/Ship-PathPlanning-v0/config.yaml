# Ship path planning, second stage (issue 7): ship_path_planning.yaml, but reaching the target (100 m)
# ends the episode with a bonus of 100. The first stage's policy circles targets 1.0-1.5 km away at
# 100-250 m (inside its turning circle) because the Gaussian pays nearly as much there as at the target;
# the bonus pays only for arriving. Started from the shipped first-stage checkpoint (see its README).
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
      terminate_on_success: true
      success_bonus: 100.0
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
  best_by: success
  progress_bar: false
rerun:
  mode: "off"
