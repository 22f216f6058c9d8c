# Docking among generated dock layouts with the ship thesis' multi-objective critic: one critic head per
# reward objective (goal, direction, obstacle, contact, leave_map), combined by the env's objective
# weights into the value the actor maximises. Set weights with env.kwargs.weights: {goal: 2.0, ...}.
extends: ship_thesis_ddpg
env:
  id: tether/Ship-Docking-v0
agent:
  multi_objective: true
