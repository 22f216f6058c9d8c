# TD3 on the MAV (issue 7): 2 sim actors of 32 envs, batch 256, a million-row replay, 5 M env steps.
extends: td3
agent:
  batch_size: 256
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
run:
  max_env_steps: 5000000
  eval_every_s: 60
