"""CASSL learning core, ROS-free: controls, Sobol design, sensitivity analysis, curriculum ranking,
policy network, training, inference, samplers and datasets. See docs/learner.md."""
