# Recorder parameters for `cassl run`: the trial records (each flushed to disk as it arrives, so a killed run
# loses none), the detections and the camera calibration. Camera images are not recorded: a 640x480 RGB-D
# pair is 2.1 MB (15 Hz: ~30 MB/s), and each trial record already holds what the policy saw (the RGB crop
# around the detection, at its place in the image). `cassl run` sets bag_name.
/**:
  ros__parameters:
    bag_dir: bags
    storage: mcap
    topics:
      - /cassl/trials
      - /perception/objects
      - /head_camera/rgb/camera_info
    types:
      - cassl_msgs/msg/GraspTrial
      - cassl_msgs/msg/DetectedObjects
      - sensor_msgs/msg/CameraInfo
    flush_topics: [/cassl/trials]
    flush_period: 1.0
    max_backlog_mb: 512.0   # MB of messages that may wait for a slow disk; beyond: dropped (not flush_topics)
    qos_depth: 100
