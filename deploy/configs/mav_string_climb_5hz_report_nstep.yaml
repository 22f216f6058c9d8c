# One change from the MAV report's set-up (mav_string_climb_5hz_report_ddpg.yaml), issue 27's ladder:
# 3-step returns (the shipped TD3 recipe's n_step) in place of 1-step ones. The algorithm (DDPG), networks,
# learning rates, tau, gamma, batch, noise, update ratio, reward and cast are the report's, unchanged.
extends: mav_string_climb_5hz_report_ddpg
agent:
  n_step: 3
