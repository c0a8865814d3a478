/**:
  ros__parameters:
    rate: 30.0
    width: 640
    height: 480
    frame_id: head_camera_rgb_optical_frame
