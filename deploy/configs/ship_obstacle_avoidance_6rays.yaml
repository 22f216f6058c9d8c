# Ship obstacle avoidance (ship_obstacle_avoidance.yaml) with six range sensors: the thesis' four (bow,
# stern, port, starboard) plus two from the bow at +-45 deg, so that a pier approached at an angle is seen
# before the bow ray meets it.
extends: ship_obstacle_avoidance
env:
  kwargs:
    obstacles:
      sensors:
        - {name: front, x_m: 87.5, y_m: 0.0, angle_deg: 0.0}
        - {name: back, x_m: -87.5, y_m: 0.0, angle_deg: 180.0}
        - {name: left, x_m: 0.0, y_m: -12.7, angle_deg: -90.0}
        - {name: right, x_m: 0.0, y_m: 12.7, angle_deg: 90.0}
        - {name: front_left, x_m: 87.5, y_m: 0.0, angle_deg: -45.0}
        - {name: front_right, x_m: 87.5, y_m: 0.0, angle_deg: 45.0}
