"""`python held_start.py HOLD_FILE [--ros-args ...]`: the recorder through `cassl.run_node`, its constructor held
at its first subscription (after it logged "recording ...") until HOLD_FILE exists, so that a test can signal the
process exactly while the node is starting. Prints "held" when it waits."""

import sys
import time
from pathlib import Path

from cassl import node_registry, run_node
from cassl.recorder.node import RecorderNode


class HeldRecorder(RecorderNode):
    held = False

    def create_subscription(self, *args, **kwargs):
        if not self.held:
            self.held = True
            print("held", flush=True)
            while not Path(sys.argv[1]).exists():
                time.sleep(0.01)
        return super().create_subscription(*args, **kwargs)


if __name__ == "__main__":
    node_registry.load_node_class = lambda name: HeldRecorder
    run_node.main(["recorder", *sys.argv[2:]])
