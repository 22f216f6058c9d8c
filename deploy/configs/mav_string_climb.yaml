# DDPG on the tethered MAV, goal 1 (climb the string), under domain randomisation.
# Networks as the MAV report gives them: 512-256-128 for actor and critic, state and action at the
# critic's input, tau 0.005.
env:
  id: tether/MAV-StringClimb-v0
agent:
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
  samples_per_insert: 32
  samples_per_insert_buffer: 50000
run:
  max_env_steps: 500000
  eval_every_s: 60
