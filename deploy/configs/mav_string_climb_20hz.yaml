# MAV goal 1, string climb at 20 Hz (issue 7), under the default domain randomisation. At the rig's 5 Hz
# the unstable pitch mode cannot be held (RESULTS.md: neither a hand-tuned PD nor an LQR can); a 20 Hz
# loop can, and its policy holds a height. (At 5 Hz TD3 learns to swing on the string instead:
# mav_string_climb_5hz.yaml.) Episodes are 30 s (600 steps) as at 5 Hz.
# The reward is per step, so returns are 4x those at 5 Hz for the same climb: compare them only with the
# baselines at the same rate (python -m deploy.studies.mav_baselines --hz 20 --episodes 50).
# gamma 0.995: a 10 s horizon at 20 Hz.
extends: mav_td3
env:
  id: tether/MAV-StringClimb-v0
  kwargs:
    max_episode_steps: 600          # 30 s at 20 Hz
    config:
      control_hz: 20.0
agent:
  gamma: 0.995
run:
  best_by: return
