# MAV goal 1, string climb at the rig's 5 Hz (issue 7), under the default domain randomisation: the
# learner of mav_string_climb_20hz.yaml, 30 s episodes (150 steps), gamma 0.98 (a 10 s horizon at 5 Hz).
# Returns are per step: compare them only with the baselines at 5 Hz (mav_baselines --episodes 50).
extends: mav_td3
env:
  id: tether/MAV-StringClimb-v0
  kwargs:
    max_episode_steps: 150          # 30 s at 5 Hz
agent:
  gamma: 0.98
run:
  best_by: return
