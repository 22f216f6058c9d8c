"""``tether rig faults``: the rig's fault matrix, each row one fault flown on the emulator.

Every row flies the rig emulator (the envs.mav world, the real firmware core behind a pty, mocap over UDP)
with the real laptop stack (``RigEnv``, safety layer, serial link guard, spool) through one fault, then
checks the whole PPM trace the firmware put out against the action envelope
(:func:`hardware_actor.emulator.ppm_trace.envelope_violations`) and the row's own expectation. The laptop
stalls run the laptop as a separate process (``tether rig record``) that is frozen with SIGSTOP; the spool
rows deliver into a real replay shard; the e-stop row stops a ``tether train`` flight.

The emulated rows run rig time at ``TIME_SCALE`` (half) the wall's pace, laptop and emulator on one
:class:`hardware_actor.clock.RigClock`: every threshold (the 100 ms of stale mocap and telemetry, the
firmware's 300 ms) and every fault's duration holds in rig seconds as on the real rig, and a machine
shared with other jobs has twice the wall time to keep up (at 1 x, the rows tripped at load ~10).

``flight``: what every row shares; ``link``, ``laptop``, ``spool``, ``learner``: the rows by what fails;
``matrix``: the rows by name, the runner and its table.
"""
