"""Algorithm 1 as a ROS-free core: the profile, the trial plan, and the driver the orchestrator node runs."""
