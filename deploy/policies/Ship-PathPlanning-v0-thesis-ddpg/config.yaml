# The resolved config of the three seed folders (their meta.json holds each one whole): deploy/configs/ship_path_planning_thesis.yaml
# (the ship thesis' DDPG) with run.seed 0, 1 and 2, one folder each, and the overrides of the pre-registered rules
# (deploy/studies/logs/rules_2026-12-18_path_planning_seeds.md): 900 s of run time, best/ picked on the 300-target
# validation suite every 90 s, no Rerun recording (progress_bar, which does not change what is learnt, shown off).
actors:
  chunk_size: 64
  cpus_per_actor: 0.5
  envs_per_actor: 16
  max_inflight_inserts: 4
  noise:
    dt: 1.0
    kind: ou
    sigma: 0.3
    theta: 0.15
  num_actors: 2
  warmup_steps: 2000
  weight_poll_s: 0.05
agent:
  actor_hidden:
  - 400
  - 300
  actor_lr: 0.0001
  algo: ddpg
  batch_size: 64
  compile: false
  critic_action_layer: 1
  critic_atoms: null
  critic_hidden:
  - 400
  - 300
  critic_lr: 0.001
  critic_warmup_updates: 0
  critic_weight_decay: 0.0
  device: cpu
  gamma: 0.99
  grad_clip_norm: null
  multi_objective: false
  n_step: 1
  policy_delay: 2
  target_noise: 0.2
  target_noise_clip: 0.5
  tau: 0.001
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
  id: tether/Ship-PathPlanning-v0
  kwargs: {}
eval_scenarios: envs/ship/suites/ship_random_val300.json
learner:
  exchange_every: 16
  prefetch_batches: 4
  publish_every: 50
  split: false
  torch_threads: 1
  updates_per_env_step: 1.0
replay:
  capacity: 300000
  min_size: 2000
  persist: true
  persist_interval_s: 5.0
  prioritized: false
  priority_alpha: 0.6
  priority_beta: 0.4
  priority_eps: 1.0e-06
  samples_per_insert: 64.0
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
  best_by: success
  call_timeout_s: 30.0
  checkpoint_every_s: 120.0
  eval_episodes: 10
  eval_every_s: 90.0
  max_env_steps: null
  max_seconds: 900.0
  progress_bar: false
  remote_grace_s: 120.0
  status_every_s: 2.0
tasks: []
