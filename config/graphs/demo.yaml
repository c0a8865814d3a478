# Backbone demo: a test-pattern head camera, a policy service that echoes requests as trial records,
# and the recorder writing both to a bag. `cassl demo` launches it, calls the service, reads the bag back.
nodes:
  - name: recorder            # first to start, last to stop: it sees every message
    node: recorder
    params: ../demo/recorder.yaml
  - name: head_camera
    node: pattern_camera
    params: ../demo/camera.yaml
  - name: policy_echo
    node: policy_echo
