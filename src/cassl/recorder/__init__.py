"""The recorder node: the graph's topics into rosbag2 bags (cassl.bag writes them)."""
