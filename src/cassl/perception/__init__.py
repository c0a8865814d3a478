"""Perception: background subtraction on RGB-D frames -> detected objects (ROS-free cores, one node)."""
