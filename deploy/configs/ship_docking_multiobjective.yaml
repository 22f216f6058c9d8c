# Docking among generated dock layouts with the ship thesis' multi-objective critic: one critic head per
# reward objective (goal, direction, obstacle, contact, leave_map), combined by the env's objective
# weights into the value the actor maximises. Set weights with env.kwargs.weights: {goal: 2.0, ...}.
env:
  id: tether/Ship-Docking-v0
agent:
  multi_objective: true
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
