# MAV goal 1, string climb at the rig's 5 Hz (the shipped MAV-StringClimb-v0-5hz policy):
# mav_string_climb_5hz.yaml with the attitude-PD demonstrations (python -m deploy.studies.record_demos
# --config mav_string_climb_5hz --controller attitude-pd --pd-height 1.3 --episodes 128 --seed 0
# --out runs/demos/climb5_pd) mixed in at a quarter of each batch.
# MAV goal 1, string climb at the rig's 5 Hz (issue 7), under the default domain randomisation: the
# learner of mav_string_climb_20hz.yaml, 30 s episodes (150 steps), gamma 0.98 (a 10 s horizon at 5 Hz).
# Returns are per step: compare them only with the baselines at 5 Hz (mav_baselines --episodes 50).
env:
  id: tether/MAV-StringClimb-v0
  kwargs:
    config:
      action: {envelope: per_step, ppm_frame_s: 0.0}  # as trained, before 2026-12-18: 200 us/step,
      # no reversal hold, commands applied at once (no PPM-frame wait)
    max_episode_steps: 150          # 30 s at 5 Hz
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
demos: [runs/demos/climb5_pd]        # record it first (above)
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
