# Twelve range sensors, one every 30 deg: bow rays from the bow, stern rays from the stern, the beam rays
# from midships.
env:
  kwargs:
    obstacles:
      sensors:
        - {name: front, x_m: 87.5, y_m: 0, angle_deg: 0.0}
        - {name: front_r30, x_m: 87.5, y_m: 0, angle_deg: 30.0}
        - {name: front_l30, x_m: 87.5, y_m: 0, angle_deg: -30.0}
        - {name: front_r60, x_m: 87.5, y_m: 0, angle_deg: 60.0}
        - {name: front_l60, x_m: 87.5, y_m: 0, angle_deg: -60.0}
        - {name: right, x_m: 0, y_m: 12.7, angle_deg: 90.0}
        - {name: left, x_m: 0, y_m: -12.7, angle_deg: -90.0}
        - {name: back_r120, x_m: -87.5, y_m: 0, angle_deg: 120.0}
        - {name: back_l120, x_m: -87.5, y_m: 0, angle_deg: -120.0}
        - {name: back_r150, x_m: -87.5, y_m: 0, angle_deg: 150.0}
        - {name: back_l150, x_m: -87.5, y_m: 0, angle_deg: -150.0}
        - {name: back, x_m: -87.5, y_m: 0, angle_deg: 180.0}
