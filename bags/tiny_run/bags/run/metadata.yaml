rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 73235223275
  files:
  - duration:
      nanoseconds: 73235223275
    message_count: 973
    path: run.mcap
    starting_time:
      nanoseconds_since_epoch: 1797357122495539737
  message_count: 973
  relative_file_paths:
  - run.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1797357122495539737
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 112
    topic_metadata:
      name: /cassl/trials
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 100
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: cassl_msgs/msg/GraspTrial
      type_description_hash: 
        RIHS01_918246a8354bf2a81bdd7c4fe2b239e77381fb9a9dfee6c74c130602fb52957a
  - message_count: 425
    topic_metadata:
      name: /perception/objects
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 100
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: cassl_msgs/msg/DetectedObjects
      type_description_hash: 
        RIHS01_8223f47cb443931c16fa641c46b1b4334061d3c5d090f8a3bc62f46df3c3195c
  - message_count: 436
    topic_metadata:
      name: /head_camera/rgb/camera_info
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 4294967295
          sec: 2147483647
        depth: 100
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 4294967295
          sec: 2147483647
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 4294967295
          sec: 2147483647
        reliability: reliable
      serialization_format: cdr
      type: sensor_msgs/msg/CameraInfo
      type_description_hash: 
        RIHS01_b3dfd68ff46c9d56c80fd3bd4ed22c7a4ddce8c8348f2f59c299e73118e7e275
  version: 9
