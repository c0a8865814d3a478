# orchestrator node (cassl.orchestrator.node); `cassl run`, `collect` and `evaluate` set run_dir, profile,
# current_bag and task (and checkpoint).
/**:
  ros__parameters:
    run_dir: "."               # the run folder (its name is the session of every trial record)
    profile: quick             # config/profiles/NAME.yaml, or a path
    task: experiment           # experiment (Algorithm 1) | collect (its quasi-random batch) | evaluate (one checkpoint)
    checkpoint: ""             # the checkpoint `evaluate` uses (cassl evaluate sets it)
    bag_dir: bags              # under run_dir: the recorder's bags, read back to resume
    current_bag: ""            # the bag this launch's recorder writes (not read back)
    startup_timeout: 120.0     # s to wait for every service, action and stream of the graph
    judge: scene               # scene: the sim's truth (the object rose by half the lift, /sim/scene);
                               # sensed: what a real robot senses (the hand's status, the depth where the object stood)
    # seconds per try of each call (then profile trial.retries more tries; each capped at trial.timeout_s)
    timeout_placement: 15.0    # placement RESET, PLACE; the scene judge's /sim/scene (not capped: a person may place)
    timeout_learn_background: 15.0  # /perception/learn_background
    timeout_detection: 5.0     # a camera frame after the reset; detections after the placement
    timeout_policy: 10.0       # /policy/get_grasp, /policy/load
    timeout_plan: 10.0         # /planner/plan
    timeout_arm: 30.0          # arm action, goal to result
    timeout_gripper: 10.0      # gripper action, goal to result
    study_methods: [cassl]     # study: the methods (cassl.experiment.methods), `cassl study --methods` sets them
    study_seeds: [0]           # study: the replicates' seeds (`cassl study --seeds`)
