# The ship thesis' set-up, kept as a named config: DDPG on the container ship's path-planning task, 2 sim
# actors on a local Ray, 300 000 env steps (about 45-70 minutes here; no stated result yet).
# Networks and hyperparameters as the ship thesis gives them (base/ship_thesis_ddpg.yaml).
extends: ship_thesis_ddpg
env:
  id: tether/Ship-PathPlanning-v0
agent:
  gamma: 0.99
actors:
  chunk_size: 64
  noise: {theta: 0.15}
replay:
  samples_per_insert: 64        # one update per env step
learner:
  publish_every: 50
run:
  eval_every_s: 60
  eval_episodes: 10
  checkpoint_every_s: 120
