# The CASSL experiment graph: `cassl run` launches it with the profile and run folder set on the orchestrator
# (and the profile's policy settings on policy_server). The orchestrator finishing stops the graph.
# The sim, perception, planner and policy server are respawned when they crash (the orchestrator runs the
# trial in flight again); a killed recorder or orchestrator stops the graph, and `cassl run` launches it again.
nodes:
  - name: recorder            # first to start, last to stop: it sees every trial record
    node: recorder
    params: ../recorder.yaml
  - name: sim_world
    node: sim_world
    respawn: true
    params: ../sim.yaml
    parameters: {real_time_factor: 1.0, fast_forward_motions: true, pause_between_goals: true,
                 kinematic_free_space: true, camera_rate: 2.0}
  - name: robot_state         # the robot model and its links on /tf, for viewers and bags
    node: robot_state
    respawn: true
  - name: perception
    node: perception
    respawn: true
    params: ../perception.yaml
    parameters: {publish_debug: false}
  - name: planner
    node: planner
    respawn: true
    params: ../planner.yaml
    parameters: {velocity_scale: 1.0, acceleration: 2.5}
  - name: policy_server
    node: policy_server
    respawn: true
    params: ../policy_server.yaml
    parameters: {torch_threads: 1}
  - name: orchestrator
    node: orchestrator
    params: ../orchestrator.yaml
