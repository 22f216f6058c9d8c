# MAV goal 3, free flight at 5 Hz (the shipped MAV-FreeFlight-v0 policy): mav_free_flight.yaml with
# --set env.kwargs.config.control_hz=5 --set env.kwargs.max_episode_steps=50 --set agent.gamma=0.99.
# MAV goal 3, free flight (issue 7): released 2 m below the anchor with the string slack, hold free flight
# (string slack, inside the 15 deg cone) for 10 s. Episodes are 10 s, so the eval's survival rate is the
# issue's metric, and best/ is picked by it. The control rate is the experiment: 50 Hz here, others with
#   --set env.kwargs.config.control_hz=20 --set env.kwargs.max_episode_steps=200
# Nominal MAV (no domain randomisation): a hand-tuned attitude PD holds 0 % of releases at any rate under
# the default randomisation (deploy/studies/mav_baselines.py --free-flight). Gaussian exploration noise is
# small because an action integrates into the PPM: noise becomes a random walk of the throttle.
# The goal's climb term is off and gamma is 0.995 (a 4 s horizon at 50 Hz): with climb reward and gamma
# 0.99 the first 50 Hz run learnt to climb out of the cone in 1.2 s (runs/mav_ff50, RESULTS.md).
env:
  id: tether/MAV-FreeFlight-v0
  kwargs:
    randomise: false
    goal:
      climb_weight: 0.0
    max_episode_steps: 50           # 10 s at 5 Hz
    config:
      action: {envelope: per_step, ppm_frame_s: 0.0}  # as trained, before 2026-12-18: 200 us/step,
      # no reversal hold, commands applied at once (no PPM-frame wait)
      control_hz: 5.0
agent:
  algo: td3
  actor_hidden: [256, 256]
  critic_hidden: [256, 256]
  critic_action_layer: 0
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  tau: 0.005
  gamma: 0.99                       # a 20 s horizon at 5 Hz
  batch_size: 256
  n_step: 3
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
learner:
  publish_every: 50
run:
  seed: 0
  max_env_steps: 5000000
  eval_every_s: 60
  eval_episodes: 20
  checkpoint_every_s: 120
  best_by: survival
  progress_bar: false
rerun:
  mode: "off"
