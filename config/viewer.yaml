# viewer node (cassl.viewer.node): the running graph on Foxglove's WebSocket protocol. `cassl run --view` adds it
# to the graph; connect Foxglove to ws://127.0.0.1:8765 and open docs/foxglove/cassl_layout.json.
/**:
  ros__parameters:
    host: 127.0.0.1          # this machine only; 0.0.0.0 serves every interface (mind who can reach it)
    port: 8765               # 0: a free one (the node's log line says which)
    topics:
      - /cassl/trials
      - /cassl/view/image
      - /cassl/view/image_markers
      - /cassl/view/markers
      - /robot_description
      - /tf_static
      - /tf
      - /head_camera/rgb/image_raw
      - /head_camera/rgb/camera_info
      - /perception/objects
    types:
      - cassl_msgs/msg/GraspTrial
      - sensor_msgs/msg/CompressedImage
      - visualization_msgs/msg/ImageMarker
      - visualization_msgs/msg/MarkerArray
      - std_msgs/msg/String
      - tf2_msgs/msg/TFMessage
      - tf2_msgs/msg/TFMessage
      - sensor_msgs/msg/Image
      - sensor_msgs/msg/CameraInfo
      - cassl_msgs/msg/DetectedObjects
    latched_topics: [/robot_description, /tf_static]
    qos_depth: 10
