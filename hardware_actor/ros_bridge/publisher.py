"""ROS 1 node standing in for the VRPN client: UDP mocap datagrams in, the three stamped topics out.

The rig emulator sends its frames here so that the real ROS path (roscore, topics, the bridge's
ApproximateTimeSynchronizer) is exercised. Run under the system Python from the repository root:
``python3 -m hardware_actor.ros_bridge.publisher [--config bridge.yaml] [--listen-port N]``.
"""

from __future__ import annotations

import argparse
import socket

import rospy
from geometry_msgs.msg import AccelStamped, PoseStamped, TwistStamped

from hardware_actor.mocap.wire import MAX_DATAGRAM_BYTES, MocapFrameError, decode
from hardware_actor.ros_bridge.common import load_config, split


def main(argv: list[str] | None = None) -> None:
    """Start the publisher node and relay datagrams until ROS shuts down."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--config")
    parser.add_argument("--listen-port", type=int)
    args = parser.parse_args(rospy.myargv(argv)[1:] if argv is None else argv)
    cfg = load_config(args.config, listen_port=args.listen_port)
    rospy.init_node("mocap_publisher")
    pubs = [
        rospy.Publisher(cfg["pose_topic"], PoseStamped, queue_size=10),
        rospy.Publisher(cfg["twist_topic"], TwistStamped, queue_size=10),
        rospy.Publisher(cfg["accel_topic"], AccelStamped, queue_size=10),
    ]
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", int(cfg["listen_port"])))
    sock.settimeout(0.1)
    dropped = 0
    while not rospy.is_shutdown():
        try:
            frame = decode(sock.recv(MAX_DATAGRAM_BYTES + 1))
        except TimeoutError:
            continue
        except MocapFrameError as exc:
            dropped += 1
            rospy.logwarn_throttle(5.0, f"mocap_publisher: dropped {dropped} bad datagrams ({exc})")
            continue
        msgs = [PoseStamped(), TwistStamped(), AccelStamped()]
        split(list(frame.values), *msgs)
        stamp = rospy.Time.from_sec(frame.stamp)
        for pub, msg in zip(pubs, msgs, strict=True):
            msg.header.stamp, msg.header.frame_id = stamp, "vicon"
            pub.publish(msg)


if __name__ == "__main__":
    main()
