/**:
  ros__parameters:
    current_bag: run
    profile: tiny
    robots:
    - ''
    run_dir: /work/runs/tiny_sample/tiny_run
    task: experiment
