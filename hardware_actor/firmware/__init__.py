"""The rig firmware: AVR C sources, their Makefile, and the ctypes bindings of the host-built core."""
