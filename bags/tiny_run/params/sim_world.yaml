/**:
  ros__parameters:
    camera_rate: 2.0
    fast_forward_motions: true
    kinematic_free_space: true
    pause_between_goals: true
    real_time_factor: 1.0
