"""ROS 1 side of motion capture: the merging bridge node, a VRPN stand-in publisher, and launch helpers.

``node.py`` and ``publisher.py`` run under the system Python (Debian's rospy); ``launch.py`` runs in the
project's venv and starts roscore and those nodes as subprocesses.
"""
