"""The robot_state node: the robot model on /robot_description, its links on /tf_static and /tf."""
