# TD3 on the ship (issue 7): a 5 s control period, 2 sim actors of 16 envs, batch 128, one update per env
# step, 1 M env steps.
extends: td3
env:
  kwargs:
    ship:
      control_period_s: 5.0
agent:
  batch_size: 128
actors:
  num_actors: 2
  envs_per_actor: 16
  chunk_size: 64
  warmup_steps: 3000
  noise: {kind: gaussian, sigma: 0.2}
replay:
  capacity: 300000
  min_size: 5000
  samples_per_insert: 128         # = batch_size: one update per env step
  samples_per_insert_buffer: 20000
run:
  max_env_steps: 1000000
  eval_every_s: 60
