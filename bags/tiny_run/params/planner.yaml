/**:
  ros__parameters:
    acceleration: 2.5
    velocity_scale: 1.0
