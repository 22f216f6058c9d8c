# MAV goal 2, cylinder climb (issue 7), at 10 Hz under the default domain randomisation. From hanging at
# rest, climb above the gate (where the 0.5 m cylinder about the anchor axis meets the string's sphere,
# 4.3 cm above hanging) and stay inside the cylinder: above the gate the string is slack, so this is free
# flight under randomisation. Height above the gate pays per step inside the cylinder; outside it, above
# the gate, is penalised. Meant to start from a free-flight policy (--init-from), hence no random warm-up.
extends: mav_td3
env:
  id: tether/MAV-CylinderClimb-v0
  kwargs:
    max_episode_steps: 300          # 30 s at 10 Hz
    config:
      control_hz: 10.0
actors:
  warmup_steps: 0
run:
  eval_every_s: 120
  best_by: return
