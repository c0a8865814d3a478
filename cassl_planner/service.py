"""The PlanArm service without ROS: a request's detections as boxes, the table at their median height, the
goal pose or joints to PlannerCore, its result as a PlanArm response (messages as data). The planner node
serves it; the in-process robot calls it directly."""

from __future__ import annotations

import math

import numpy as np

from cassl_base import description as rd
from cassl_base.camera import Intrinsics
from cassl_msgs.srv import PlanArm
from cassl_planner import requests
from cassl_planner.core import PlannerCore
from cassl_planner.joint_trajectory import Trajectory, trajectory_msg
from cassl_planner.obstacles import detection_box

CODES = {requests.OK: PlanArm.Request.RESULT_OK,
         requests.INVALID_REQUEST: PlanArm.Request.RESULT_INVALID_REQUEST,
         requests.UNREACHABLE: PlanArm.Request.RESULT_UNREACHABLE,
         requests.GOAL_IN_COLLISION: PlanArm.Request.RESULT_GOAL_IN_COLLISION,
         requests.NO_PLAN: PlanArm.Request.RESULT_NO_PLAN}


class PlanService:
    """Answers PlanArm requests with the core, turning detections into boxes with the camera's model."""

    def __init__(self, core: PlannerCore, intrinsics: Intrinsics, camera: tuple[np.ndarray, np.ndarray],
                 padding: float) -> None:
        self.core, self.intrinsics, self.camera, self.padding = core, intrinsics, camera, padding

    def answer(self, request: PlanArm.Request) -> tuple[PlanArm.Response, requests.PlanResult]:
        """The response and the core's result; a request that cannot be handled is INVALID_REQUEST."""
        try:
            result = self.solve(request)
        except Exception as exc:  # a bad request must never take the service down
            result = requests.PlanResult(requests.INVALID_REQUEST, f"request could not be handled: {exc}")
        response = PlanArm.Response(result=CODES[result.code], message=result.message,
                                    planning_time=float(result.planning_time))
        if result.code == requests.OK:
            response.trajectory = trajectory_msg(Trajectory(result.times, result.positions, result.velocities))
        return response, result

    def solve(self, request: PlanArm.Request) -> requests.PlanResult:
        frame = request.goal_pose.header.frame_id
        if not request.goal_joints and frame not in ("", rd.BASE_FRAME):
            return requests.PlanResult(requests.INVALID_REQUEST,
                                       f"goal_pose must be in {rd.BASE_FRAME}, got frame '{frame}'")
        pose = request.goal_pose.pose
        boxes, heights = [], []
        for obj in request.obstacles.objects:
            roi = obj.bbox
            if not (math.isfinite(obj.height_pc) and math.isfinite(obj.table_height)) or roi.width == 0 \
                    or roi.height == 0:
                return requests.PlanResult(requests.INVALID_REQUEST, f"obstacle {obj.id} has no finite heights or bbox")
            boxes.append(detection_box(str(obj.id), (roi.x_offset, roi.y_offset, roi.width, roi.height),
                                       obj.height_pc, obj.table_height, self.intrinsics, *self.camera, self.padding))
            heights.append(obj.table_height)
        table = float(np.median(heights)) if heights else None
        return self.core.plan(
            list(request.start.name), list(request.start.position),
            goal_position=[pose.position.x, pose.position.y, pose.position.z],
            goal_quaternion=[pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w],
            goal_joints=list(request.goal_joints), obstacles=boxes, allowed_contacts=set(request.allowed_contacts),
            table_height=table, max_checks=int(request.max_checks), time_budget=float(request.time_budget),
            seed=int(request.seed))
