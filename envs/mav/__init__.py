"""Tethered flapping-wing MAV: config, physics, mocap estimator, PPM cast, goals and Gymnasium envs."""
