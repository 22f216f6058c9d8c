# MAV waypoint hover at 10 Hz (the shipped MAV-Waypoint-v0 policy): mav_waypoint.yaml with
# --set env.kwargs.config.control_hz=10 --set env.kwargs.max_episode_steps=200 --set actors.warmup_steps=0,
# started with --init-from runs/mav_ff10/best (the 10 Hz free-flight policy).
# MAV goal 3, waypoint hover (issue 7): from the free-flight release (2 m below the anchor, string slack)
# reach the waypoint (0, 0, 1.5), 0.3 m above the release point, and stay within 0.1 m of it for 5 s.
# info["success"] reports that hold, so best/ is picked by the success rate. 5 Hz (the rig's rate, and the
# lowest rate at which free flight was held), nominal MAV, 20 s episodes. Fine-tune from the free-flight
# policy, which already holds the MAV in the cone at 5 Hz:
#   tether train --config mav_waypoint --init-from deploy/policies/MAV-FreeFlight-v0 --set actors.warmup_steps=0
env:
  id: tether/MAV-Waypoint-v0
  kwargs:
    randomise: false
    max_episode_steps: 200          # 20 s at 10 Hz
    config:
      action: {envelope: per_step, ppm_frame_s: 0.0}  # as trained, before 2026-12-18: 200 us/step,
      # no reversal hold, commands applied at once (no PPM-frame wait)
      control_hz: 10.0
agent:
  algo: td3
  actor_hidden: [256, 256]
  critic_hidden: [256, 256]
  critic_action_layer: 0
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  tau: 0.005
  gamma: 0.99
  batch_size: 256
  n_step: 3
actors:
  num_actors: 2
  envs_per_actor: 32
  chunk_size: 128
  warmup_steps: 0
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
  best_by: success
  progress_bar: false
rerun:
  mode: "off"
