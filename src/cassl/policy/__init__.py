"""The policy server: checking GetGraspPolicy requests and answering them with the learner (service_core.py,
ROS-free), and its node (node.py)."""
