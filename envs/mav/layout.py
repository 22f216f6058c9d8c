"""The 23-value observation layout, identical in the sim and on the rig (report §4.2 + the PPM)."""

from __future__ import annotations

MOCAP_NAMES: tuple[str, ...] = (
    "px", "py", "pz",  # position, m, world (Vicon) frame
    "qx", "qy", "qz", "qw",  # attitude body->world, scalar last, canonical qw >= 0
    "vx", "vy", "vz",  # linear velocity, m/s, world
    "wx", "wy", "wz",  # angular velocity, rad/s (frame: MocapConfig.angular_frame)
    "ax", "ay", "az",  # linear acceleration, m/s^2, world, kinematic (no gravity)
    "alx", "aly", "alz",  # angular acceleration, rad/s^2 (same frame as w)
)  # fmt: skip
PPM_NAMES: tuple[str, ...] = ("ppm1", "ppm2", "ppm3", "ppm4")  # current channel values, us
OBS_NAMES: tuple[str, ...] = MOCAP_NAMES + PPM_NAMES

MOCAP_DIM = len(MOCAP_NAMES)  # 19
OBS_DIM = len(OBS_NAMES)  # 23
ACT_DIM = 4

POS = slice(0, 3)
QUAT = slice(3, 7)
VEL = slice(7, 10)
OMEGA = slice(10, 13)
ACC = slice(13, 16)
ALPHA = slice(16, 19)
PPM = slice(19, 23)
