# MAV goal 3, waypoint hover (issue 7): from the free-flight release (2 m below the anchor, string slack)
# reach the waypoint (0, 0, 1.5), 0.3 m above the release point, and stay within 0.1 m of it for 5 s.
# info["success"] reports that hold, so best/ is picked by the success rate. 5 Hz (the rig's rate, and the
# lowest rate at which free flight was held), nominal MAV, 20 s episodes. Fine-tune from the free-flight
# policy, which already holds the MAV in the cone at 5 Hz:
#   tether train --config mav_waypoint --init-from deploy/policies/MAV-FreeFlight-v0 --set actors.warmup_steps=0
extends: mav_td3
env:
  id: tether/MAV-Waypoint-v0
  kwargs:
    randomise: false
    max_episode_steps: 100          # 20 s at 5 Hz
    config:
      control_hz: 5.0
run:
  best_by: success
