# Ship obstacle avoidance with the ship thesis' 4 range sensors (front, back, left, right: the env's
# default), otherwise the shipped 24-ray recipe (deploy/policies/Ship-ObstacleAvoidance-v0/config.yaml):
# 1500 m range, random-segment layouts half the time, best/ picked on the 300-layout validation suite.
# Issue 27's open goal: >= 95 % of a generated test suite with 4 sensors.
extends: ship_obstacle_avoidance_24rays
env:
  kwargs:
    obstacles:
      sensors:
        - {name: front, x_m: 87.5, y_m: 0, angle_deg: 0.0}
        - {name: back, x_m: -87.5, y_m: 0, angle_deg: 180.0}
        - {name: left, x_m: 0, y_m: -12.7, angle_deg: -90.0}
        - {name: right, x_m: 0, y_m: 12.7, angle_deg: 90.0}
      layouts: [random, random, piers, channel]   # drawn uniformly: random layouts half the time
