# One change from the MAV report's set-up (mav_string_climb_5hz_report_ddpg.yaml), issue 27's ladder: the
# reward of the shipped 5 Hz policy (StringClimbGoal's defaults: the height held above hanging, per step,
# with the wear and crash penalties) in place of the report's upward velocity. The algorithm (DDPG),
# networks, learning rates, tau, batch, noise, update ratio and cast are the report's, unchanged.
extends: mav_string_climb_5hz_report_ddpg
env:
  kwargs:
    goal: {height_weight: 1.0, climb_weight: 0.0, wear_weight: 0.05, crash_penalty: 10.0}
