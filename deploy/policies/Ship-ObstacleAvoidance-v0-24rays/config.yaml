# The resolved config of the three seed folders (their meta.json holds each one whole): the shipped
# deploy/policies/Ship-ObstacleAvoidance-v0/config.yaml with run.seed 1, 2 and 3, one folder each, and the
# 900 s cap (rerun off and the progress bar, which do not change what is learnt, shown off).
actors:
  chunk_size: 64
  cpus_per_actor: 0.5
  envs_per_actor: 16
  max_inflight_inserts: 4
  noise:
    dt: 1.0
    kind: gaussian
    sigma: 0.2
    theta: 0.15
  num_actors: 2
  warmup_steps: 3000
  weight_poll_s: 0.05
agent:
  actor_hidden:
  - 256
  - 256
  actor_lr: 0.0003
  algo: td3
  batch_size: 128
  compile: false
  critic_action_layer: 0
  critic_atoms: null
  critic_hidden:
  - 256
  - 256
  critic_lr: 0.0003
  critic_warmup_updates: 0
  critic_weight_decay: 0.0
  device: cpu
  gamma: 0.99
  grad_clip_norm: null
  multi_objective: false
  n_step: 3
  policy_delay: 2
  target_noise: 0.2
  target_noise_clip: 0.5
  tau: 0.005
  v_max: 100.0
  v_min: -100.0
cluster:
  address: null
  allow_no_auth: false
  namespace: tether
  num_cpus: null
  object_store_mb: 256
compare_with: null
demos: []
env:
  id: tether/Ship-ObstacleAvoidance-v0
  kwargs:
    max_episode_steps: 120
    obstacles:
      contact_penalty: 50.0
      layouts:
      - random
      - random
      - piers
      - channel
      range_m: 1500.0
      sensors:
      - angle_deg: 0.0
        name: front
        x_m: 87.5
        y_m: 0
      - angle_deg: 15.0
        name: front_r15
        x_m: 87.5
        y_m: 0
      - angle_deg: -15.0
        name: front_l15
        x_m: 87.5
        y_m: 0
      - angle_deg: 30.0
        name: front_r30
        x_m: 87.5
        y_m: 0
      - angle_deg: -30.0
        name: front_l30
        x_m: 87.5
        y_m: 0
      - angle_deg: 45.0
        name: front_r45
        x_m: 87.5
        y_m: 0
      - angle_deg: -45.0
        name: front_l45
        x_m: 87.5
        y_m: 0
      - angle_deg: 60.0
        name: front_r60
        x_m: 87.5
        y_m: 0
      - angle_deg: -60.0
        name: front_l60
        x_m: 87.5
        y_m: 0
      - angle_deg: 75.0
        name: front_r75
        x_m: 87.5
        y_m: 0
      - angle_deg: -75.0
        name: front_l75
        x_m: 87.5
        y_m: 0
      - angle_deg: 90.0
        name: right
        x_m: 0
        y_m: 12.7
      - angle_deg: -90.0
        name: left
        x_m: 0
        y_m: -12.7
      - angle_deg: 105.0
        name: back_r105
        x_m: -87.5
        y_m: 0
      - angle_deg: -105.0
        name: back_l105
        x_m: -87.5
        y_m: 0
      - angle_deg: 120.0
        name: back_r120
        x_m: -87.5
        y_m: 0
      - angle_deg: -120.0
        name: back_l120
        x_m: -87.5
        y_m: 0
      - angle_deg: 135.0
        name: back_r135
        x_m: -87.5
        y_m: 0
      - angle_deg: -135.0
        name: back_l135
        x_m: -87.5
        y_m: 0
      - angle_deg: 150.0
        name: back_r150
        x_m: -87.5
        y_m: 0
      - angle_deg: -150.0
        name: back_l150
        x_m: -87.5
        y_m: 0
      - angle_deg: 165.0
        name: back_r165
        x_m: -87.5
        y_m: 0
      - angle_deg: -165.0
        name: back_l165
        x_m: -87.5
        y_m: 0
      - angle_deg: 180.0
        name: back
        x_m: -87.5
        y_m: 0
      sigma_m: 60.0
    ship:
      control_period_s: 5.0
eval_scenarios: envs/ship/suites/ship_layouts_val300.json
learner:
  exchange_every: 16
  prefetch_batches: 4
  publish_every: 50
  split: false
  torch_threads: 1
  updates_per_env_step: 1.0
replay:
  capacity: 300000
  min_size: 5000
  persist: true
  persist_interval_s: 5.0
  prioritized: false
  priority_alpha: 0.6
  priority_beta: 0.4
  priority_eps: 1.0e-06
  samples_per_insert: 128.0
  samples_per_insert_buffer: 20000.0
  segment_rows: 50000
  shards: 1
  source_capacity: {}
  source_fractions: {}
rerun:
  address: null
  application_id: tether
  connect_timeout_s: 0.5
  env_indices:
  - 0
  every_k_episodes: 10
  every_n_steps: 1
  flush_every_s: 2.0
  grpc_port: 9876
  log_all: false
  max_errors: 50
  mode: 'off'
  recording_id: null
  rrd_dir: null
  trail_points: 300
  web_port: 9090
rig: null
run:
  best_by: survival
  call_timeout_s: 30.0
  checkpoint_every_s: 120.0
  eval_episodes: 20
  eval_every_s: 240.0
  max_env_steps: 2000000
  max_seconds: 900.0
  progress_bar: false
  remote_grace_s: 120.0
  seed: 1
  status_every_s: 2.0
tasks: []
