# MAV goal 2, cylinder climb (issue 7), at 10 Hz under the default domain randomisation. From hanging at
# rest, climb above the gate (where the 0.5 m cylinder about the anchor axis meets the string's sphere,
# 4.3 cm above hanging) and stay inside the cylinder: above the gate the string is slack, so this is free
# flight under randomisation. Height above the gate pays per step inside the cylinder; outside it, above
# the gate, is penalised. Meant to start from a free-flight policy (--init-from), hence no random warm-up.
env:
  id: tether/MAV-CylinderClimb-v0
  kwargs:
    max_episode_steps: 300          # 30 s at 10 Hz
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
  eval_every_s: 120
  eval_episodes: 20
  checkpoint_every_s: 120
  best_by: return
  progress_bar: false
rerun:
  mode: "off"
