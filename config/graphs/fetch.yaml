# CASSL on a real Fetch whose gripper is a Robotiq 3-finger hand: `cassl run --graph fetch` (collect, evaluate
# and study take --graph too). No sim node: the robot's drivers must be up, and someone answers the placement
# step: `cassl placement` in a second terminal (a person), or a bin routine serving the same service.
# What the graph expects from the robot, in the root namespace (one robot):
#   /head_camera/rgb/image_raw               sensor_msgs/Image rgb8, frame head_camera_rgb_optical_frame (the
#                                            Fetch's OpenNI2 camera), any rate (2 Hz is enough)
#   /head_camera/depth_registered/image_raw  sensor_msgs/Image, registered to the RGB: 16UC1 mm (OpenNI2) or 32FC1 m
#   /head_camera/rgb/camera_info             sensor_msgs/CameraInfo (only recorded: the intrinsics are parameters)
#   /joint_states                            sensor_msgs/JointState with the 7 arm joints, 20 Hz or more
#   /arm_controller/follow_joint_trajectory  control_msgs/action/FollowJointTrajectory (fetch_bringup's arm_controller)
#   /gripper/change_grasping_mode            robotiq_3f_interfaces/srv/ChangeGraspingMode  } the ros2_robotiq_3f_gripper
#   /gripper/gripper_cmd                     control_msgs/action/GripperCommand, normalised } driver, started in the
#   /gripper/status                          robotiq_3f_interfaces/msg/Status               } namespace `gripper`
#   /wrist_wrench                            geometry_msgs/WrenchStamped: a wrist force sensor's (a Robotiq FT 300,
#                                            remapped here), for the guarded approach (guarded_move)
#   /placement                               cassl_msgs/srv/SceneCommand: `cassl placement`, or your bin routine
# The camera's pose and the arm's kinematics are cassl_base.description's (the Fetch URDF's, head at pan 0 and
# tilt HEAD_TILT): point the head there, or set the planner's and perception's camera parameters; measure your
# table's height for guarded_move and the planner. Success is judged from the hand's status and the depth where
# the object stood (judge: sensed); a person's placement may take up to timeout_placement seconds.
# Remaps for other driver names go under a node's `remap:` (see docs/real_robot.md).
nodes:
  - name: recorder            # first to start, last to stop: it sees every trial record
    node: recorder
    params: ../recorder.yaml
  - name: perception
    node: perception
    respawn: true
    params: ../perception.yaml
    parameters: {publish_debug: false}
  - name: planner
    node: planner
    respawn: true
    params: ../planner.yaml
  - name: guarded_move        # ours: the guarded approach from the arm controller and the wrist force sensor
    node: guarded_move
    respawn: true
  - name: policy_server
    node: policy_server
    respawn: true
    params: ../policy_server.yaml
    parameters: {torch_threads: 1}
  - name: orchestrator
    node: orchestrator
    params: ../orchestrator.yaml
    parameters: {judge: sensed, timeout_placement: 600.0}
