# DDPG as the ship thesis gives it: actor and critic 400-300, the action into the critic's second layer,
# actor lr 1e-4, critic lr 1e-3, tau 1e-3, batch 64, replay 300 000; 2 sim actors of 16 envs, OU noise.
agent:
  actor_hidden: [400, 300]
  critic_hidden: [400, 300]
  critic_action_layer: 1
  actor_lr: 1.0e-4
  critic_lr: 1.0e-3
  tau: 1.0e-3
  batch_size: 64
actors:
  num_actors: 2
  envs_per_actor: 16
  warmup_steps: 2000
  noise: {kind: ou, sigma: 0.3}
replay:
  capacity: 300000
  min_size: 2000
  samples_per_insert: 64
  samples_per_insert_buffer: 20000
run:
  max_env_steps: 300000
