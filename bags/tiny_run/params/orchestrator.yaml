/**:
  ros__parameters:
    current_bag: run
    profile: tiny
    robots:
    - ''
    run_dir: /tmp/tiny_run
    task: experiment
