"""Nodes for the backbone demo graph (config/graphs/demo.yaml): a test camera and a policy echo."""
