"""The hardware actor for the real rig: serial protocol, firmware, safety layer, mocap in, emulator."""
