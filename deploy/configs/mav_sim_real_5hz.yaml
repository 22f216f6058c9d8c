# Sim + real at the rig's 5 Hz (issue 7, item 5): MAV goal 1 (string climb, height reward) learnt from
# sim actors and the hardware actor flying the rig emulator as the "real" MAV, three times faster than
# real time. The emulated MAV is one fixed airframe outside the sim's randomisation (slower motors, a
# weaker battery, slower servos), so sim and "real" differ on purpose. The arms of the study set
# replay.source_fractions (and actors.num_actors) on the command line: see deploy/studies/RESULTS.md.
# The study's arms before 2026-12-17 ran without a tilt limit in the sim, which the rig has (80 deg); the
# 2026-12-17 arms add --set env.kwargs.goal.max_tilt_deg=80. The recipe that met the goal (25 % real, actor lr
# 1e-5, from MAV-StringClimb-v0-5hz-tilt80): RESULTS.md, "Keeping the sim prior, after the MDP fix".
# The learner is mav_string_climb_5hz.yaml's.
extends: mav_string_climb_5hz
actors:
  num_actors: 1
  warmup_steps: 2000
replay:
  min_size: 2000
  samples_per_insert: 1024          # up to 4 updates per inserted row (learner.updates_per_env_step binds first)
  source_fractions: {sim: 0.5, real: 0.5}
learner:
  updates_per_env_step: 1.0         # a mix's sim steps count, so a mix gets ~4 updates per real transition and
                                    # real-only 1; the study ran real-only at 1 and at 4 (--set ...=4)
run:
  eval_episodes: 20                 # in sim (the nominal-randomised MAV); the rig's own curve is episodes.jsonl
rig:
  emulate: true
  time_scale: 3.0                   # 15 real transitions a second instead of 5
  auto_reset: false                 # the emulator's operator stand-in hangs the MAV still before each
                                    # episode (stillness detection would wait on its slow pendulum swing)
  max_episode_steps: 150
  spool_dir: runs/rig0/spool        # set per arm: RUN_DIR/spool
  chunk_size: 16
  noise: {kind: gaussian, sigma: 0.1}
  emulator_mav:                     # outside RandomisationConfig's spans
    airframe: {tau_motor_s: 0.15, k_bat: 0.84, servo_omega_rad_s: 20.0}
    randomisation: {enabled: false}
