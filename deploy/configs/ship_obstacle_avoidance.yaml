# Ship obstacle avoidance (issue 7): only the 4 range sensors and the ship's own motion are observed; no
# goal. Generated channel, pier and random-segment layouts. 5 s control period, 120-step episodes (600 s):
# an episode is passed when the ship lives all of it without contact. The sensors' range, penalty and
# contact cost: base/ship_obstacles.yaml.
extends: [ship_td3, ship_obstacles]
env:
  id: tether/Ship-ObstacleAvoidance-v0
  kwargs:
    max_episode_steps: 120          # 600 s at 5 s per step
run:
  best_by: survival
