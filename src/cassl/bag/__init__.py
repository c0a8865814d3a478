"""rosbag2 bags without rosbag2_py: the typestore, a flushable writer, reading and recovery (rosbags)."""
