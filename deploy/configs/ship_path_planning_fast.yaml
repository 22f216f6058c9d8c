# The main job's task (laptop.yaml: path planning with the arrival bonus, 15 minutes, the 300-target
# validation suite) with a FastTD3-style recipe (Seo et al. 2025): many envs in one actor, large batches,
# few updates per env step, a C51 critic with TD3's min, tau 0.1. Issue 25 item 3; compared with
# laptop.yaml on wall-clock to the same validation success in the README (Benchmarks, Learning).
extends: laptop
agent:
  batch_size: 1024
  critic_atoms: 101
  v_min: -60.0        # per-step rewards lie in [-0.5, 1.5]; arrival adds 100 and ends the episode
  v_max: 160.0
  tau: 0.1
actors:
  num_actors: 1       # the other core is the learner's
  envs_per_actor: 256
  chunk_size: 256
  warmup_steps: 6000  # random transitions, as laptop.yaml's two actors take in all
replay:
  capacity: 1000000
  min_size: 20000
  samples_per_insert: 8          # one update of 1024 rows per 128 env steps
  samples_per_insert_buffer: 50000
