"""ROS 1 node: merge PoseStamped/TwistStamped/AccelStamped by approximate time, forward as UDP msgpack.

Run under the system Python from the repository root:
``python3 -m hardware_actor.ros_bridge.node [--config bridge.yaml] [--udp-port N]``.
"""

from __future__ import annotations

import argparse
import socket

import message_filters
import rospy
from geometry_msgs.msg import AccelStamped, PoseStamped, TwistStamped

from hardware_actor.mocap.wire import MocapFrame, encode
from hardware_actor.ros_bridge.common import load_config, merge


def main(argv: list[str] | None = None) -> None:
    """Start the bridge node and spin until ROS shuts down."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--config")
    parser.add_argument("--udp-port", type=int)
    args = parser.parse_args(rospy.myargv(argv)[1:] if argv is None else argv)
    cfg = load_config(args.config, udp_port=args.udp_port)
    target = (cfg["udp_host"], int(cfg["udp_port"]))
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rospy.init_node("mocap_bridge")
    subs = [
        message_filters.Subscriber(cfg["pose_topic"], PoseStamped),
        message_filters.Subscriber(cfg["twist_topic"], TwistStamped),
        message_filters.Subscriber(cfg["accel_topic"], AccelStamped),
    ]
    sync = message_filters.ApproximateTimeSynchronizer(subs, int(cfg["queue_size"]), float(cfg["slop_s"]))
    seq = [0]

    def forward(pose: PoseStamped, twist: TwistStamped, accel: AccelStamped) -> None:
        frame = MocapFrame(seq[0], pose.header.stamp.to_sec(), tuple(merge(pose, twist, accel)))
        seq[0] += 1
        sock.sendto(encode(frame), target)

    sync.registerCallback(forward)
    rospy.loginfo("mocap_bridge: %s -> udp %s:%d", [s.name for s in subs], *target)
    rospy.spin()


if __name__ == "__main__":
    main()
