# Recorder parameters for the backbone demo: the head-camera stream and the trial records.
/**:
  ros__parameters:
    bag_dir: bags
    storage: mcap
    topics:
      - /head_camera/rgb/image_raw
      - /head_camera/depth_registered/image_raw
      - /head_camera/rgb/camera_info
      - /cassl/trials
    types:
      - sensor_msgs/msg/Image
      - sensor_msgs/msg/Image
      - sensor_msgs/msg/CameraInfo
      - cassl_msgs/msg/GraspTrial
    flush_topics: [/cassl/trials]
    latched_topics: [/cassl/trials]   # the echo keeps its answers for a late-matched recorder
    flush_period: 1.0
    max_backlog_mb: 512.0   # MB of messages that may wait for a slow disk; beyond: dropped (not flush_topics)
    qos_depth: 100
