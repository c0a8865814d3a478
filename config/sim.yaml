# sim_world node (cassl_sim.node): python -m cassl.run_node sim_world --ros-args --params-file config/sim.yaml
/**:
  ros__parameters:
    seed: 0                  # seeds placement draws and depth noise (SceneCommand PLACE re-seeds placement)
    real_time_factor: 1.0    # sim seconds per wall second; 0 = as fast as the machine can
    fast_forward_motions: false  # as fast as it can while an arm or gripper goal runs (streams then per wall s)
    pause_between_goals: false   # physics only while an arm or gripper goal runs; between goals the clock follows the wall
    kinematic_free_space: false  # free-space arm motions (gripper open, hand touching nothing) and opens without dynamics
    camera_rate: 15.0        # Hz of sim time, RGB + depth + camera_info
    joint_state_rate: 50.0   # Hz of sim time
    clock_rate: 100.0        # Hz of sim time, /clock
    depth_noise: true        # range-growing depth noise (camera.py)
    use_egl: true            # EGL renderer when the plugin loads, else the tiny renderer
    initial_objects: [""]    # library ids placed at start ("" = none)
    sim_services: true       # also /sim/scene and guarded_move; false: only a real robot's interfaces (the Fetch's
                             # arm, the Robotiq hand, the head camera, a wrist force sensor's wrist_wrench) and placement
