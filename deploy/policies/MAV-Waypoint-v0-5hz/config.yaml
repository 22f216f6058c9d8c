# MAV waypoint hover at 5 Hz (the shipped MAV-Waypoint-v0-5hz policy): the resolved config of run
# runs/mav_wp5f, i.e. mav_waypoint.yaml with
#   --set actors.warmup_steps=0 --set actors.noise.sigma=0.05 --set env.kwargs.goal.hover_weight=4.0
#   --set env.kwargs.goal.approach_weight=3.0 --set env.kwargs.goal.approach_scale_m=0.05
#   --set agent.target_noise=0.05 --set agent.target_noise_clip=0.1 --set agent.actor_lr=1e-4
#   (that actor_lr never applied: --init-from restored the checkpoint's Adam rate, so the whole chain
#   trained at 3e-4; the bug is fixed, and actor_lr below says what ran, unlike meta.json)
#   --set run.eval_episodes=50
# started with --init-from runs/mav_wp5d/checkpoint (see README.md for the chain).
env:
  id: tether/MAV-Waypoint-v0
  kwargs:
    randomise: false
    max_episode_steps: 100
    config:
      action: {envelope: per_step, ppm_frame_s: 0.0}  # as trained, before 2026-12-18: 200 us/step,
      # no reversal hold, commands applied at once (no PPM-frame wait)
      control_hz: 5.0
    goal:
      hover_weight: 4.0
      approach_weight: 3.0
      approach_scale_m: 0.05
agent:
  algo: td3
  actor_hidden:
  - 256
  - 256
  critic_hidden:
  - 256
  - 256
  critic_action_layer: 0
  actor_lr: 0.0003
  critic_lr: 0.0003
  critic_weight_decay: 0.0
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  n_step: 3
  grad_clip_norm: null
  policy_delay: 2
  target_noise: 0.05
  target_noise_clip: 0.1
  multi_objective: false
  device: cpu
actors:
  num_actors: 2
  envs_per_actor: 32
  chunk_size: 128
  warmup_steps: 0
  noise:
    kind: gaussian
    sigma: 0.05
    theta: 0.15
    dt: 1.0
  max_inflight_inserts: 4
  weight_poll_s: 0.05
  cpus_per_actor: 0.5
demos: []
eval_scenarios: null
tasks: []
replay:
  capacity: 1000000
  source_capacity: {}
  source_fractions: {}
  prioritized: false
  priority_alpha: 0.6
  priority_beta: 0.4
  priority_eps: 1.0e-06
  min_size: 10000
  samples_per_insert: 64.0
  samples_per_insert_buffer: 50000.0
  shards: 1
  persist: true
  persist_interval_s: 5.0
  segment_rows: 50000
learner:
  publish_every: 50
  updates_per_env_step: 1.0
  torch_threads: 1
  prefetch_batches: 4
run:
  seed: 0
  max_env_steps: 5000000
  max_seconds: 2100.0
  checkpoint_every_s: 120.0
  eval_every_s: 60.0
  eval_episodes: 50
  best_by: success
  status_every_s: 2.0
  progress_bar: false
  call_timeout_s: 30.0
cluster:
  address: null
  num_cpus: null
  object_store_mb: 256
  namespace: tether
rerun:
  mode: 'off'
  address: null
  application_id: tether
  recording_id: null
  rrd_dir: null
  grpc_port: 9876
  web_port: 9090
  env_indices:
  - 0
  every_k_episodes: 10
  every_n_steps: 1
  log_all: false
  trail_points: 300
  flush_every_s: 2.0
  connect_timeout_s: 0.5
  max_errors: 50
rig: null
