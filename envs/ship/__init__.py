"""Container-ship environments: the MSS 4-DOF ``container.m`` model and the path-planning, obstacle
avoidance and docking tasks (registered as ``tether/Ship-*`` on import)."""
