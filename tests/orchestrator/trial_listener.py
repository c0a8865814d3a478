"""A participant that listens to /cassl/trials until SIGINT (or SECONDS) and prints how many records it received.

    trial_listener.py SECONDS      (its DDS settings come from the environment)
"""

import signal
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from cassl_msgs.msg import GraspTrial

signal.signal(signal.SIGINT, signal.default_int_handler)  # a KeyboardInterrupt, even when started in the background
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = rclpy.create_node("trial_listener")
received = []
node.create_subscription(GraspTrial, "/cassl/trials", received.append,
                         QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
end = time.monotonic() + float(sys.argv[1])
try:
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.2)
except KeyboardInterrupt:
    pass
print(f"received {len(received)}", flush=True)
