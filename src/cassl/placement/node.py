"""`placement_prompt`: the `placement` service (cassl_msgs/SceneCommand) answered by a person at the console.

Run it with `cassl placement` in a terminal beside the robot. Each request is printed as an instruction
(cassl.placement.prompt) and waits for the reply on the console's input; the answer is stamped with the
node's clock when the reply comes, so the orchestrator waits for camera frames taken after it. Requests
are served one at a time.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from typing import TextIO

from rclpy.node import Node

from cassl.placement import prompt
from cassl_msgs.srv import SceneCommand

COMMANDS = {SceneCommand.Request.PLACE: prompt.PLACE, SceneCommand.Request.CLEAR: prompt.CLEAR,
            SceneCommand.Request.RESET: prompt.RESET}


def pose_2d(pose) -> prompt.Pose2D:
    q = pose.orientation
    return prompt.Pose2D(pose.position.x, pose.position.y, 2 * math.atan2(q.z, q.w))


class PlacementPromptNode(Node):
    """Serves `placement` by asking the person at `console` (input and output streams)."""

    def __init__(self, known: Callable[[str], bool], console_in: TextIO = sys.stdin,
                 console_out: TextIO = sys.stdout, **kwargs) -> None:
        super().__init__("placement_prompt", **kwargs)
        self.known, self.console_in, self.console_out = known, console_in, console_out
        self.create_service(SceneCommand, "placement", self._serve)
        self.get_logger().info("placement_prompt up: each placement request is asked on this console")

    def _say(self, text: str) -> None:
        print(text, file=self.console_out, flush=True)

    def _serve(self, request, response):
        command = COMMANDS.get(request.command)
        refused = f"unknown command {request.command} (0 place, 1 clear, 2 reset)" if command is None else \
            prompt.handles(command, request.object_ids)
        if refused:
            self.get_logger().error(f"placement: {refused}")
            response.success, response.message = False, refused
            return response
        self._say(prompt.question(command, request.object_ids, [pose_2d(p) for p in request.poses]))
        result = None
        while result is None:
            self._say("Press Enter when done, type the id of the object you put if it is another, or 'skip'.")
            line = self.console_in.readline()
            result = prompt.answer(command, request.object_ids, line if line else None, self.known)
            if result is None:
                self._say(f"{line.strip()!r} is not an object id of config/objects.yaml.")
        if result.success and command == prompt.PLACE and result.object_ids != tuple(request.object_ids):
            self.get_logger().warning(f"placement: {result.message} (asked for {', '.join(request.object_ids)})")
        response.success, response.message = result.success, result.message
        response.object_ids = list(result.object_ids)
        if result.success and tuple(request.object_ids) == result.object_ids:
            response.poses = list(request.poses)  # where it was asked to go; a person reports no pose
        response.stamp = self.get_clock().now().to_msg()
        return response
