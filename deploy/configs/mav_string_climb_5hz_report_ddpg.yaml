# The MAV report's set-up on goal 1, string climb at the rig's 5 Hz (issue 27: the seeds' own DDPG as a
# row): its DDPG (base/mav_report_ddpg.yaml) and its reward, upward velocity alone ("a positive reward for
# upward velocity and a negative reward if it has a downward velocity ... no additional reward functions
# needed for this goal"): no height term, no wear or crash penalty. Its action is the change of PPM, at most
# zeta = 200 us per step, applied at once: the per-step envelope of the shipped 5 Hz TD3 policy, so the two
# rows share the cast. The default domain randomisation and 30 s episodes (150 steps) of that policy.
extends: mav_report_ddpg
env:
  id: tether/MAV-StringClimb-v0
  kwargs:
    goal: {height_weight: 0.0, climb_weight: 1.0, wear_weight: 0.0, crash_penalty: 0.0}
    config:
      action: {envelope: per_step, ppm_frame_s: 0.0}
    max_episode_steps: 150          # 30 s at 5 Hz
learner:
  publish_every: 50
run:
  eval_episodes: 20
  checkpoint_every_s: 120
  best_by: return
