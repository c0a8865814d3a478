# Recorder parameters for `cassl run`: the trial records (each flushed to disk as it arrives, so a killed run
# loses none), the detections and the camera calibration, and what a viewer shows (Foxglove: docs/foxglove.md):
# the robot model and its transforms, and per trial the decision's frame (JPEG), its box and patch, the grasp's
# markers (cassl.orchestrator.view; the profile's `view` says how much). The camera's stream is not recorded: a
# 640x480 RGB-D pair is 2.1 MB (15 Hz: ~30 MB/s). `cassl run` sets bag_name.
/**:
  ros__parameters:
    bag_dir: bags
    storage: mcap
    topics:
      - /cassl/trials
      - /perception/objects
      - /head_camera/rgb/camera_info
      - /robot_description
      - /tf_static
      - /tf
      - /cassl/view/image
      - /cassl/view/image_markers
      - /cassl/view/depth
      - /cassl/view/markers
    types:
      - cassl_msgs/msg/GraspTrial
      - cassl_msgs/msg/DetectedObjects
      - sensor_msgs/msg/CameraInfo
      - std_msgs/msg/String
      - tf2_msgs/msg/TFMessage
      - tf2_msgs/msg/TFMessage
      - sensor_msgs/msg/CompressedImage
      - visualization_msgs/msg/ImageMarker
      - sensor_msgs/msg/Image
      - visualization_msgs/msg/MarkerArray
    latched_topics: [/robot_description, /tf_static]   # published once (transient local): kept for a late reader
    flush_topics: [/cassl/trials]
    flush_period: 1.0
    max_backlog_mb: 512.0   # MB of messages that may wait for a slow disk; beyond: dropped (not flush_topics)
    qos_depth: 100
