# DDPG as the MAV report gives it (../shared/reference/seeds, section 2.3.2): actor and critic 512-256-128,
# the action concatenated with the observation at the critic's input, tau 0.005 (its example), one update
# per env step (its Algorithm 1). Where the report is silent (learning rates, batch, gamma, noise, weight
# decay) this project's DDPG defaults stand: Lillicrap et al.'s actor lr 1e-4, critic lr 1e-3, batch 64,
# gamma 0.99, OU noise (sigma 0.2, theta 0.15), no weight decay, 1-step returns.
agent:
  algo: ddpg
  actor_hidden: [512, 256, 128]
  critic_hidden: [512, 256, 128]
  critic_action_layer: 0
  tau: 0.005
actors:
  num_actors: 2
  envs_per_actor: 32
  chunk_size: 128
  warmup_steps: 5000
  noise: {kind: ou, sigma: 0.2, theta: 0.15}
replay:
  capacity: 1000000
  min_size: 10000
  samples_per_insert: 64            # batch 64: one update per env step
  samples_per_insert_buffer: 50000
run:
  max_env_steps: 5000000
  eval_every_s: 60
