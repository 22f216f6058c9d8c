# Ship obstacle avoidance with 24 range sensors, one every 15 deg; otherwise as
# ship_obstacle_avoidance_12rays.yaml (read its notes). With 12 rays the 1500 m rays are 400 m apart at
# 780 m, so a 100-600 m random segment can lie between two rays until late; the 12-ray policy's misses
# were such segments. best/ is picked on the 300-layout validation suite (every 4 min).
extends: ship_obstacle_avoidance_12rays
env:
  kwargs:
    obstacles:
      sensors:
        - {name: front, x_m: 87.5, y_m: 0, angle_deg: 0.0}
        - {name: front_r15, x_m: 87.5, y_m: 0, angle_deg: 15.0}
        - {name: front_l15, x_m: 87.5, y_m: 0, angle_deg: -15.0}
        - {name: front_r30, x_m: 87.5, y_m: 0, angle_deg: 30.0}
        - {name: front_l30, x_m: 87.5, y_m: 0, angle_deg: -30.0}
        - {name: front_r45, x_m: 87.5, y_m: 0, angle_deg: 45.0}
        - {name: front_l45, x_m: 87.5, y_m: 0, angle_deg: -45.0}
        - {name: front_r60, x_m: 87.5, y_m: 0, angle_deg: 60.0}
        - {name: front_l60, x_m: 87.5, y_m: 0, angle_deg: -60.0}
        - {name: front_r75, x_m: 87.5, y_m: 0, angle_deg: 75.0}
        - {name: front_l75, x_m: 87.5, y_m: 0, angle_deg: -75.0}
        - {name: right, x_m: 0, y_m: 12.7, angle_deg: 90.0}
        - {name: left, x_m: 0, y_m: -12.7, angle_deg: -90.0}
        - {name: back_r105, x_m: -87.5, y_m: 0, angle_deg: 105.0}
        - {name: back_l105, x_m: -87.5, y_m: 0, angle_deg: -105.0}
        - {name: back_r120, x_m: -87.5, y_m: 0, angle_deg: 120.0}
        - {name: back_l120, x_m: -87.5, y_m: 0, angle_deg: -120.0}
        - {name: back_r135, x_m: -87.5, y_m: 0, angle_deg: 135.0}
        - {name: back_l135, x_m: -87.5, y_m: 0, angle_deg: -135.0}
        - {name: back_r150, x_m: -87.5, y_m: 0, angle_deg: 150.0}
        - {name: back_l150, x_m: -87.5, y_m: 0, angle_deg: -150.0}
        - {name: back_r165, x_m: -87.5, y_m: 0, angle_deg: 165.0}
        - {name: back_l165, x_m: -87.5, y_m: 0, angle_deg: -165.0}
        - {name: back, x_m: -87.5, y_m: 0, angle_deg: 180.0}
eval_scenarios: envs/ship/suites/ship_layouts_val300.json   # picks best/ (validation, seed 123)
run:
  eval_every_s: 240
  eval_episodes: 20             # unused: eval_scenarios flies the 300 validation layouts
