# MAV goal 1, string climb at the rig's 5 Hz within the rig's 80 deg tilt envelope (the shipped
# MAV-StringClimb-v0-5hz-tilt80 policy): mav_string_climb_5hz.yaml with --set env.kwargs.goal.max_tilt_deg=80
# --set actors.warmup_steps=0 --set agent.critic_warmup_updates=5000, started with
# --init-from deploy/policies/MAV-StringClimb-v0-5hz (no demonstrations).
env:
  id: tether/MAV-StringClimb-v0
  kwargs:
    config:
      action: {envelope: per_step, ppm_frame_s: 0.0}  # as trained, before 2026-12-18: 200 us/step,
      # no reversal hold, commands applied at once (no PPM-frame wait)
    max_episode_steps: 150          # 30 s at 5 Hz
    goal:
      max_tilt_deg: 80              # the rig's safety tilt: the episode ends (crash) where the rig's would
agent:
  algo: td3
  actor_hidden: [256, 256]
  critic_hidden: [256, 256]
  critic_action_layer: 0
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  tau: 0.005
  gamma: 0.98
  batch_size: 256
  n_step: 3
  critic_warmup_updates: 5000      # the critic learns the new crash ends before the actor follows
actors:
  num_actors: 2
  envs_per_actor: 32
  chunk_size: 128
  warmup_steps: 0                   # started from a trained policy: no random warm-up
  noise: {kind: gaussian, sigma: 0.1}
replay:
  capacity: 1000000
  min_size: 10000
  samples_per_insert: 64            # a quarter update per env step
  samples_per_insert_buffer: 50000
learner:
  publish_every: 50
run:
  seed: 0
  max_env_steps: 5000000
  eval_every_s: 60
  eval_episodes: 20
  checkpoint_every_s: 120
  best_by: return
  progress_bar: false
rerun:
  mode: "off"
