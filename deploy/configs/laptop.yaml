# The README's main job: DDPG on the container ship's path-planning task, 2 sim actors on a local Ray.
# Networks and hyperparameters as the ship thesis gives them (actor/critic 400-300, action into the
# critic's second layer, actor lr 1e-4, critic lr 1e-3, tau 1e-3, batch 64, replay 300 000).
env:
  id: tether/Ship-PathPlanning-v0
agent:
  actor_hidden: [400, 300]
  critic_hidden: [400, 300]
  critic_action_layer: 1
  actor_lr: 1.0e-4
  critic_lr: 1.0e-3
  tau: 1.0e-3
  gamma: 0.99
  batch_size: 64
actors:
  num_actors: 2
  envs_per_actor: 16
  chunk_size: 64
  warmup_steps: 2000
  noise: {kind: ou, sigma: 0.3, theta: 0.15}
replay:
  capacity: 300000
  min_size: 2000
  samples_per_insert: 64        # one update per env step
  samples_per_insert_buffer: 20000
learner:
  publish_every: 50
run:
  max_env_steps: 300000
  eval_every_s: 60
  eval_episodes: 10
  checkpoint_every_s: 120
