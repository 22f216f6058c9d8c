# MAV StringClimb: 2 sim actors plus the rig actor; with `rig.emulate: true` the RigEmulator (real firmware
# core on a pty, UDP mocap) runs inside the rig actor, so `tether train --config deploy/configs/mav_sim_real.yaml`
# works on one laptop. For the real rig set `emulate: false` (and the serial port) and join the rig laptop
# with `--resources='{"rig": 1}'` (hardware_actor/README.md, "The rig actor on Ray").
# The learner is mav_string_climb.yaml's (the MAV report's networks).
extends: mav_string_climb
actors:
  envs_per_actor: 8
  chunk_size: 64
replay:
  capacity: 500000
  source_fractions: {sim: 0.5, real: 0.5}   # real rows are few: each batch still holds half of them
run:
  max_env_steps: 200000
  checkpoint_every_s: 60
rig:
  emulate: true
  auto_reset: false            # the emulator's operator stand-in steadies the MAV; a real rig waits for confirm or stillness
  spool_dir: runs/rig0/spool
  chunk_size: 16
  noise: {kind: gaussian, sigma: 0.1}
  emulator_stale_mocap_s: 0.3        # the emulator shares this laptop's CPU with training: its limits
  emulator_telemetry_timeout_s: 0.3  # are wider than the real rig's 0.1 s (which emulate: false always keeps)
