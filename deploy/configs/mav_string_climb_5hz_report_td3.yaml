# One change from the MAV report's set-up (mav_string_climb_5hz_report_ddpg.yaml), issue 27's ladder: TD3
# in place of DDPG (twin critics with the min in the target, target-policy smoothing, the actor and the
# targets updated every second critic update: this project's TD3 defaults). The networks, learning rates,
# tau, batch, noise, update ratio, reward and cast are the report's, unchanged.
extends: mav_string_climb_5hz_report_ddpg
agent:
  algo: td3
