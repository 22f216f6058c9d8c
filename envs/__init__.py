"""Gymnasium environments: ``envs.ship`` (container ship) and ``envs.mav`` (tethered flapping-wing MAV).

Importing ``envs`` registers every ``tether/*`` id with Gymnasium.
"""

import envs.mav  # registers tether/MAV-*
import envs.ship  # noqa: F401  registers tether/Ship-*
from envs.factory import make_vector_env

__all__ = ["make_vector_env"]
