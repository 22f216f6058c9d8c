"""Every benchmark, one module each; each prints its figures (``python -m deploy.bench.NAME``).

``core`` (``tether bench core``: the distributed core, built from ``acting``, ``learner_updates``,
``replay_throughput``, ``memory``, ``learning``, ``sb3_ddpg``, ``common`` and ``report``), ``chaos``
(``tether bench chaos``: the fault soak), ``mav_env`` and ``ship_env`` (env throughput),
``rerun_logging`` (the cost of rollout logging) and ``rig_latency`` (mocap in -> PPM out on the emulator).
"""
