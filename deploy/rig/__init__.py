"""``tether rig ...``: the rig laptop's commands (``cli``), flying a checkpoint (``fly``) and the fault
matrix (``faults``)."""
