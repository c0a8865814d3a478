# perception node (cassl.perception.node): python -m cassl.run_node perception --ros-args --params-file config/perception.yaml
/**:
  ros__parameters:
    background_frames: 5       # RGB-D pairs whose per-pixel medians are the empty-table background
    learn_on_start: true       # learn from the first frames; else only on perception/learn_background
    learn_timeout: 10.0        # s the learn_background service waits for its frames
    publish_debug: true        # perception/debug_image (rgb8) with the detections drawn
    frame_queue: 30            # RGB and depth images queued a stream (2 s at 15 Hz) while the node is busy
    camera_position: [0.0]     # [x, y, z] of head_camera_rgb_optical_frame in base_link; [0.0]: robot model
    camera_orientation: [0.0]  # [x, y, z, w]; [0.0]: robot model
    # foreground (background.py)
    n_sigma: 4.0               # depth step needed, in sensor noise sigmas at that range
    depth_noise_k: 0.002       # sigma = k z^2 [m]
    min_depth_step: 0.008      # m, never less than this
    color_threshold: 40.0      # colour change (0-255, after lighting-gain compensation) that extends a mask
    color_reach: 6             # px from depth foreground a colour change may extend it
    open_size: 3               # px, opening kernel against depth-noise speckles
    close_size: 5              # px, closing kernel against holes
    # detection (detection.py)
    min_area: 150              # px, smaller blobs are ignored
    min_points: 30             # valid depth readings an object needs
    merge_gap: 4               # px, mask parts this close are one object
    top_percentile: 97.0       # H_pc: this percentile of the object's point heights
    edge_erode: 2              # px trimmed off the mask before H_pc
    table_min_z: 0.3           # m, the table plane is searched above this height
    table_band: 0.015          # m, plane inlier band
    table_bin: 0.005           # m, height histogram bin seeding the plane
