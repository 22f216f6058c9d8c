# MAV goal 3, free flight (issue 7): released 2 m below the anchor with the string slack, hold free flight
# (string slack, inside the 15 deg cone) for 10 s. Episodes are 10 s, so the eval's survival rate is the
# issue's metric, and best/ is picked by it. The control rate is the experiment: 50 Hz here, others with
#   --set env.kwargs.config.control_hz=20 --set env.kwargs.max_episode_steps=200
# Nominal MAV (no domain randomisation): a hand-tuned attitude PD holds 0 % of releases at any rate under
# the default randomisation (deploy/studies/mav_baselines.py --free-flight). Gaussian exploration noise is
# small because an action integrates into the PPM: noise becomes a random walk of the throttle.
# The goal's climb term is off and gamma is 0.995 (a 4 s horizon at 50 Hz): with climb reward and gamma
# 0.99 the first 50 Hz run learnt to climb out of the cone in 1.2 s (runs/mav_ff50, RESULTS.md).
extends: mav_td3
env:
  id: tether/MAV-FreeFlight-v0
  kwargs:
    randomise: false
    goal:
      climb_weight: 0.0
    max_episode_steps: 500          # 10 s at 50 Hz
    config:
      control_hz: 50.0
agent:
  gamma: 0.995
run:
  best_by: survival
