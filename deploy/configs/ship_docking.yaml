# Ship docking (issue 7): reach a berth (within 100 m of the middle of a pier slot) among generated quay
# and pier layouts, with the goal errors, the ship's motion and the 4 range sensors observed. Reaching the
# berth ends the episode with a bonus of 100 (the env default); contact costs 50 and ends it too.
# 5 s control period, 120-step episodes (600 s); goal Gaussian sigma 250 m as in path planning. Range
# sensors as obstacle avoidance (base/ship_obstacles.yaml): see a pier before it is too late to turn.
extends: [ship_td3, ship_obstacles]
env:
  id: tether/Ship-Docking-v0
  kwargs:
    max_episode_steps: 120          # 600 s at 5 s per step
    goal:
      covariance_m2: [[62500.0, 0.0], [0.0, 62500.0]]
      direction_weight: 0.5
run:
  best_by: success
