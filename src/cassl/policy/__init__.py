"""ROS-free core of the policy server: checking GetGraspPolicy requests and answering them with the learner."""
