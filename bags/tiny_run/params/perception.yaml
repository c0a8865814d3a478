/**:
  ros__parameters:
    publish_debug: false
