# The resolved config of the three MAV-StringClimb-v0-5hz-report-nstep runs (seed 1's; seeds 2 and 3 differ
# only in run.seed), as tether wrote it into each best/meta.json. Recipe:
# deploy/configs/mav_string_climb_5hz_report_nstep.yaml; rules: deploy/studies/logs/rules_2026-12-24_mav_report_nstep.md.
actors:
  chunk_size: 128
  cpus_per_actor: 0.5
  envs_per_actor: 32
  max_inflight_inserts: 4
  noise:
    dt: 1.0
    kind: ou
    sigma: 0.2
    theta: 0.15
  num_actors: 2
  warmup_steps: 5000
  weight_poll_s: 0.05
agent:
  actor_hidden:
  - 512
  - 256
  - 128
  actor_lr: 0.0001
  algo: ddpg
  batch_size: 64
  compile: false
  critic_action_layer: 0
  critic_atoms: null
  critic_hidden:
  - 512
  - 256
  - 128
  critic_lr: 0.001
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
  id: tether/MAV-StringClimb-v0
  kwargs:
    config:
      action:
        envelope: per_step
        ppm_frame_s: 0.0
    goal:
      climb_weight: 1.0
      crash_penalty: 0.0
      height_weight: 0.0
      wear_weight: 0.0
    max_episode_steps: 150
eval_scenarios: null
learner:
  exchange_every: 16
  prefetch_batches: 4
  publish_every: 50
  split: false
  torch_threads: 1
  updates_per_env_step: 1.0
replay:
  capacity: 1000000
  min_size: 10000
  persist: true
  persist_interval_s: 5.0
  prioritized: false
  priority_alpha: 0.6
  priority_beta: 0.4
  priority_eps: 1.0e-06
  samples_per_insert: 64.0
  samples_per_insert_buffer: 50000.0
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
  best_by: return
  call_timeout_s: 30.0
  checkpoint_every_s: 120.0
  eval_episodes: 20
  eval_every_s: 60.0
  max_env_steps: 5000000
  max_seconds: 900.0
  progress_bar: true
  remote_grace_s: 120.0
  seed: 1
  status_every_s: 2.0
tasks: []
