# MAV goal 1, string climb at 20 Hz (the shipped MAV-StringClimb-v0 policy): mav_string_climb_20hz.yaml with
# the attitude-PD demonstrations (python -m deploy.studies.record_demos --config mav_string_climb_20hz
# --controller attitude-pd --pd-height 2.0 --episodes 64 --seed 0 --out runs/demos/climb20_pd2) mixed in at
# a quarter of each batch.
# MAV goal 1, string climb at 20 Hz (issue 7), under the default domain randomisation. At the rig's 5 Hz
# the unstable pitch mode cannot be held (RESULTS.md: neither a hand-tuned PD nor an LQR can); a 20 Hz
# loop can, and its policy holds a height. (At 5 Hz TD3 learns to swing on the string instead:
# mav_string_climb_5hz.yaml.) Episodes are 30 s (600 steps) as at 5 Hz.
# The reward is per step, so returns are 4x those at 5 Hz for the same climb: compare them only with the
# baselines at the same rate (python -m deploy.studies.mav_baselines --hz 20 --episodes 50).
# gamma 0.995: a 10 s horizon at 20 Hz.
env:
  id: tether/MAV-StringClimb-v0
  kwargs:
    max_episode_steps: 600          # 30 s at 20 Hz
    config:
      action: {envelope: per_step, ppm_frame_s: 0.0}  # as trained, before 2026-12-18: 200 us/step,
      # no reversal hold, commands applied at once (no PPM-frame wait)
      control_hz: 20.0
agent:
  algo: td3
  actor_hidden: [256, 256]
  critic_hidden: [256, 256]
  critic_action_layer: 0
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  tau: 0.005
  gamma: 0.995
  batch_size: 256
  n_step: 3
demos: [runs/demos/climb20_pd2]      # record it first (above)
actors:
  num_actors: 2
  envs_per_actor: 32
  chunk_size: 128
  warmup_steps: 5000
  noise: {kind: gaussian, sigma: 0.1}
replay:
  capacity: 1000000
  min_size: 10000
  samples_per_insert: 64            # a quarter update per env step
  samples_per_insert_buffer: 50000
  source_fractions: {sim: 0.75, demo: 0.25}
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
