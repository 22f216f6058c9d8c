# MAV StringClimb: 2 sim actors plus the rig actor; with `rig.emulate: true` the RigEmulator (real firmware
# core on a pty, UDP mocap) runs inside the rig actor, so `tether train --config deploy/configs/mav_sim_real.yaml`
# works on one laptop. For the real rig set `emulate: false` (and the serial port) and join the rig laptop
# with `--resources='{"rig": 1}'` (hardware_actor/README.md, "The rig actor on Ray").
env:
  id: tether/MAV-StringClimb-v0
agent:                         # as mav_string_climb.yaml (the MAV report's networks)
  actor_hidden: [512, 256, 128]
  critic_hidden: [512, 256, 128]
  critic_action_layer: 0
  actor_lr: 1.0e-4
  critic_lr: 1.0e-3
  tau: 0.005
  gamma: 0.99
  batch_size: 128
actors:
  num_actors: 2
  envs_per_actor: 8
  chunk_size: 64
  warmup_steps: 2000
  noise: {kind: ou, sigma: 0.2, theta: 0.15}
replay:
  capacity: 500000
  min_size: 5000
  source_fractions: {sim: 0.5, real: 0.5}   # real rows are few: each batch still holds half of them
  samples_per_insert: 32
  samples_per_insert_buffer: 50000
run:
  max_env_steps: 200000
  eval_every_s: 60
  checkpoint_every_s: 60
rig:
  emulate: true
  auto_reset: false            # the emulator's operator stand-in steadies the MAV; a real rig waits for confirm or stillness
  spool_dir: runs/rig0/spool
  chunk_size: 16
  noise: {kind: gaussian, sigma: 0.1}
  emulator_stale_mocap_s: 0.3        # the emulator shares this laptop's CPU with training: its limits
  emulator_telemetry_timeout_s: 0.3  # are wider than the real rig's 0.1 s (which emulate: false always keeps)
