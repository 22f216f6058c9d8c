"""The rig emulator: the MAV (envs.mav physics), the Vicon and the Arduino, behind the real protocols."""
