# The issue-7 TD3 learner, shared by the MAV and ship recipes: 256-256 actor and critic, state and action
# at the critic's input, 3-step returns, lr 3e-4, tau 0.005. The batch and the replay are the task's
# (mav_td3.yaml, ship_td3.yaml).
agent:
  algo: td3
  actor_hidden: [256, 256]
  critic_hidden: [256, 256]
  critic_action_layer: 0
  actor_lr: 3.0e-4
  critic_lr: 3.0e-4
  tau: 0.005
  gamma: 0.99
  n_step: 3
learner:
  publish_every: 50
run:
  seed: 0
  eval_episodes: 20
  checkpoint_every_s: 120
  progress_bar: false
rerun:
  mode: "off"
