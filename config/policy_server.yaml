# Policy server parameters (python -m cassl.run_node policy_server --ros-args --params-file config/policy_server.yaml).
/**:
  ros__parameters:
    checkpoint: ""        # checkpoint to load at start; "" = none (only MODE_RANDOM answers until /policy/load)
    n_patches: 150        # patches sampled inside the bounding box per request (the paper's 150)
    patch_scale: 1.0      # patch side = patch_scale * max(box width, box height)
    epsilon_post: 0.15    # MODE_CASSL_STAGE: epsilon for the controls learned in earlier stages
    epsilon_pre: 0.7      # MODE_CASSL_STAGE: epsilon for the controls still to learn
    device: cpu           # torch device
    torch_threads: 2      # CPU threads for inference
