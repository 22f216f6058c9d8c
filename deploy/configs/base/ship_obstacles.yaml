# The ship's range sensors and contact in obstacle avoidance and docking (issue 7). The sensor penalty is
# narrowed (sigma 60 m, thesis 100 m) and contact made dearer (50) so that a narrow channel's walls never
# make an early crash worth more than 600 s of sensor penalties (with sigma 100 m and penalty 10 it would
# be). Sensor range 1500 m (default 500 m): with its 10 deg rudder the ship advances ~990 m before it has
# turned 90 deg, so a wall first seen 500 m ahead cannot be avoided (the thesis also widened its range).
env:
  kwargs:
    obstacles:
      range_m: 1500.0
      sigma_m: 60.0
      contact_penalty: 50.0
