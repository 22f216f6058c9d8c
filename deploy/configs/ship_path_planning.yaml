# Ship path planning (issue 7): TD3 with 3-step returns on a 5 s control period, so that one
# 900 s episode (the random suite's time limit) is 180 decisions and gamma 0.99 spans ~500 s.
# Targets 500-3000 m from random starts at any heading; tighter goal Gaussian (250 m) than the thesis'
# 500 m so that passing within 100 m is worth more than passing at 300 m.
extends: ship_td3
env:
  id: tether/Ship-PathPlanning-v0
  kwargs:
    max_episode_steps: 180          # 900 s at 5 s per step
    goal:
      covariance_m2: [[62500.0, 0.0], [0.0, 62500.0]]
      direction_weight: 0.5
      target_distance_m: [500.0, 3000.0]
