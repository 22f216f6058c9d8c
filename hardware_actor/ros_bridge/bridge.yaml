# Topics the Vicon VRPN client publishes, and where the merged 19-value frames go.
pose_topic: /vrpn_client_node/mav/pose
twist_topic: /vrpn_client_node/mav/twist
accel_topic: /vrpn_client_node/mav/accel
queue_size: 10
slop_s: 0.005          # ApproximateTimeSynchronizer tolerance between the three stamps
udp_host: 127.0.0.1    # the hardware actor's UdpMocapSource
udp_port: 9870
listen_port: 9871      # publisher.py only: where the emulator sends frames to be published
