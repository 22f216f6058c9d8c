# DDPG on Gymnasium's Pendulum-v1: the smoke test of the whole distributed loop (2 sim actors).
env:
  id: Pendulum-v1
agent:
  actor_hidden: [256, 256]
  critic_hidden: [256, 256]
  critic_action_layer: 0
  actor_lr: 1.0e-3
  critic_lr: 1.0e-3
  tau: 0.005
  gamma: 0.99
  batch_size: 128
actors:
  num_actors: 2
  envs_per_actor: 2
  chunk_size: 16
  warmup_steps: 500
  noise: {kind: gaussian, sigma: 0.1}
replay:
  capacity: 100000
  min_size: 1000
  samples_per_insert: 128      # = batch_size: one update per env step
  samples_per_insert_buffer: 5000
learner:
  publish_every: 20
run:
  max_env_steps: 20000
  eval_every_s: 15
  eval_episodes: 5
  checkpoint_every_s: 30
