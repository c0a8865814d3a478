"""The robot without a simulator: what the sim, the planner, perception and the orchestrator share (ROS-free)."""
