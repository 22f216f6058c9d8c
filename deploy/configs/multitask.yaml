# Two tasks in one run: one replay service (a table per task), one learner process (an agent per task),
# every actor serving one task. The top level is the ship; `tasks` adds the MAV.
env:
  id: tether/Ship-PathPlanning-v0
agent: {actor_hidden: [400, 300], critic_hidden: [400, 300], critic_action_layer: 1, tau: 1.0e-3, batch_size: 64}
actors: {num_actors: 1, envs_per_actor: 16, warmup_steps: 1000}
tasks:
  - env: {id: tether/MAV-StringClimb-v0}
    agent: {actor_hidden: [512, 256, 128], critic_hidden: [512, 256, 128], critic_action_layer: 0, tau: 0.005, batch_size: 128}
    actors: {num_actors: 1, envs_per_actor: 16, warmup_steps: 1000}
replay:
  min_size: 1000
  samples_per_insert: 64
  samples_per_insert_buffer: 20000
run:
  max_env_steps: 200000
