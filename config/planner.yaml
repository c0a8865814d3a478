# planner node (cassl_planner.node): python -m cassl.run_node planner --ros-args --params-file config/planner.yaml
/**:
  ros__parameters:
    planner: EST               # OMPL geometric planner: EST, BiEST, ProjEST, RRTConnect, RRT, KPIECE1, BKPIECE1, PRM
    max_checks: 20000          # collision checks an OMPL search may make when the request's max_checks is 0: its bound,
                               # a count, so a seeded search ends the same way whatever the load (~1 s here; IK is
                               # bounded by ik_restarts)
    time_budget: 5.0           # s a search that has not spent its checks may run (a guard against a slow machine)
    resolution: 0.02           # rad (L2 in joint space) between collision checks along a motion
    collision_margin: 0.02     # m kept from the table, floor and objects; covers what the arm moves between two checks
    self_margin: 0.01          # m kept from its own base, torso and upper arm (HOME is within 2 cm of the torso)
    planner_range: 1.0         # rad, longest tree edge (0: OMPL's default)
    goal_bias: 0.5             # EST: chance of extending towards the goal (OMPL and MoveIt default 0.05: ~4x slower here)
    simplify: true             # reduceVertices + ropeShortcutPath on the solution
    velocity_scale: 0.5        # fraction of each joint's velocity limit
    acceleration: 1.5          # rad/s^2 per joint
    sample_period: 0.05        # s between trajectory points
    ik_restarts: 30            # IK seeds: the start, HOME, then random
    seed: 0                    # OMPL's and the IK restarts' random numbers
    table_height: .nan         # m; .nan: cassl_base.workcell.TABLE_HEIGHT (a request's detections override it)
    obstacle_padding: 0.01     # m added around each detection's box
    fx: 570.3422               # intrinsics that turn detection bboxes into boxes
    fy: 570.3422
    cx: 319.5
    cy: 239.5
    camera_position: [0.0]     # [x, y, z] of head_camera_rgb_optical_frame in base_link; [0.0]: robot model
    camera_orientation: [0.0]  # [x, y, z, w]; [0.0]: robot model
