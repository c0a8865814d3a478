"""What the project's action servers share (the sim's arm and gripper, the guarded_move node)."""

# Seconds a finished goal's result is kept for a late get_result (rclpy's default is 900). Every status message
# of an action carries every goal the server still keeps, and each client turns all of them into Python objects:
# at 900 s, a few thousand trials into a run, the orchestrator spent half its CPU on status messages and the
# trial rate fell. The orchestrator asks for a goal's result as soon as the goal is accepted.
RESULT_TIMEOUT = 10
