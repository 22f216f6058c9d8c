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
  best_by: return
  progress_bar: false
rerun:
  mode: "off"
