# MAV goal 1 (string climb) under domain randomisation, issue 7's run: the report's networks
# (512-256-128, state and action at the critic's input, tau 0.005) with TD3 in place of DDPG.
env:
  id: tether/MAV-StringClimb-v0
agent:
  algo: td3
  actor_hidden: [512, 256, 128]
  critic_hidden: [512, 256, 128]
  critic_action_layer: 0
  actor_lr: 1.0e-4
  critic_lr: 1.0e-3
  tau: 0.005
  gamma: 0.99
  batch_size: 128
actors:
  num_actors: 2
  envs_per_actor: 32
  chunk_size: 128
  warmup_steps: 2000
  noise: {kind: ou, sigma: 0.2, theta: 0.15}
replay:
  capacity: 1000000
  min_size: 5000
  samples_per_insert: 32          # a quarter update per env step
  samples_per_insert_buffer: 50000
run:
  seed: 0
  max_env_steps: 2000000
  eval_every_s: 60
  eval_episodes: 10
  checkpoint_every_s: 120
  progress_bar: false
rerun:
  mode: "off"
