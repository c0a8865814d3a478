/**:
  ros__parameters:
    epsilon_post: 0.15
    epsilon_pre: 0.7
    n_patches: 20
    torch_threads: 1
