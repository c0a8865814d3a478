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

stopped = []
# a flag, not a KeyboardInterrupt: one raised inside spin_once can leave its executor half torn down
signal.signal(signal.SIGINT, lambda *_: stopped.append(True))
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = rclpy.create_node("trial_listener")
received = []
node.create_subscription(GraspTrial, "/cassl/trials", received.append,
                         QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
end = time.monotonic() + float(sys.argv[1])
while not stopped and time.monotonic() < end:
    rclpy.spin_once(node, timeout_sec=0.2)
print(f"received {len(received)}", flush=True)
node.destroy_node()
rclpy.shutdown()
