"""`planner`: the PlanArm service at planner/plan, over PlannerCore (OMPL EST by default).

A request's goal is a TCP (grasp_frame) pose in base_link (goal_pose; frame_id '' or base_link), or
goal_joints when given. Obstacles are the request's detections, each a box from its image bbox and heights
(see obstacles.py; the camera model is the robot model's unless `camera_position`/`camera_orientation`
are set, intrinsics `fx, fy, cx, cy`); the table top is at their median H_table (else `table_height`, else
the workcell's nominal table, cassl_base.workcell). The hand may touch the detections listed in
allowed_contacts (by id; "table": the table).
The trajectory starts at the request's start and names the 7 arm joints. `planner`, `max_checks` and
`time_budget` may be changed while running (ros2 param set). The process must leave with os._exit (cassl.run_node does),
see planning.py.
"""

from __future__ import annotations

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node

from cassl_base import description as rd
from cassl_base.camera import Intrinsics
from cassl_base.errors import ConfigError
from cassl_base.transforms import quaternion_matrix
from cassl_msgs.srv import PlanArm
from cassl_planner import requests
from cassl_planner.core import PlannerCore
from cassl_planner.planning import PLANNERS
from cassl_planner.service import PlanService


class PlannerNode(Node):
    """Serves collision-free arm trajectories."""

    single_threaded = True  # every callback in the default group, one at a time: one thread serves them as well

    def __init__(self, **kwargs) -> None:
        super().__init__("planner", **kwargs)
        p = self.declare_parameter
        defaults = requests.PlannerConfig()
        values = {k: type(v)(p(k, v).value) for k, v in vars(defaults).items()}
        config = requests.PlannerConfig(**values)
        error = config.check()
        if config.planner not in PLANNERS:
            error = error or f"unknown planner '{config.planner}'; known: {', '.join(PLANNERS)}"
        intr = Intrinsics()
        self.intrinsics = Intrinsics(intr.width, intr.height, float(p("fx", intr.fx).value),
                                     float(p("fy", intr.fy).value), float(p("cx", intr.cx).value),
                                     float(p("cy", intr.cy).value))
        self.padding = float(p("obstacle_padding", 0.01).value)
        position = [float(v) for v in p("camera_position", [0.0]).value]
        orientation = [float(v) for v in p("camera_orientation", [0.0]).value]
        if len(position) == 3 and len(orientation) == 4:
            self.camera = (np.array(position), quaternion_matrix(orientation))
        elif len(position) == 1 and len(orientation) == 1:
            self.camera = rd.camera_pose()
        else:
            error = error or "give both camera_position [x, y, z] and camera_orientation [x, y, z, w], or neither"
        if self.padding < 0:
            error = error or "obstacle_padding must be >= 0"
        if error:
            raise ConfigError(f"planner: {error}")
        self.core = PlannerCore(config)
        self.service = PlanService(self.core, self.intrinsics, self.camera, self.padding)
        self.add_on_set_parameters_callback(self._on_parameters)
        self.create_service(PlanArm, "planner/plan", self._plan)
        self.get_logger().info(f"planner up ({config.planner}, {config.max_checks} collision checks a search, "
                               f"guard {config.time_budget} s)")

    def _on_parameters(self, params) -> SetParametersResult:
        for param in params:
            if param.name == "planner" and param.value not in PLANNERS:
                return SetParametersResult(successful=False, reason=f"unknown planner '{param.value}'")
            if param.name == "time_budget" and not (isinstance(param.value, float) and param.value > 0):
                return SetParametersResult(successful=False, reason="time_budget must be a float > 0")
            if param.name == "max_checks" and not (isinstance(param.value, int) and param.value >= 1):
                return SetParametersResult(successful=False, reason="max_checks must be an integer >= 1")
            if param.name not in ("planner", "max_checks", "time_budget"):
                return SetParametersResult(successful=False, reason=f"'{param.name}' is fixed at start")
        for param in params:
            if param.name == "planner":
                self.core.select_planner(param.value)
            else:
                setattr(self.core.config, param.name, param.value)
        return SetParametersResult(successful=True)

    def _plan(self, request: PlanArm.Request, response: PlanArm.Response) -> PlanArm.Response:
        response, result = self.service.answer(request)
        text = f"plan: {result.message} ({result.planning_time:.3f} s)"
        if result.code == requests.OK:
            self.get_logger().info(text)
        else:
            self.get_logger().warning(text)
        return response
