# The CASSL graph split across two containers from one image (docker/build.sh), joined over DDS:
#   robot:   the robot's drivers (sim_world; on a real robot, leave it out: the robot runs its own drivers)
#   learner: recorder, perception, planner, policy server and orchestrator, with the run folder
# Both launch the same graph file; --nodes / --skip-nodes say which nodes run where, --address / --peers join
# them (DDS discovery by unicast to the two services' own addresses on the `link` network, which has no route
# out). Each container has its own shared memory, used between the nodes inside it. The learner starts once the
# robot is healthy (its nodes discovered over DDS: `cassl health`, the image's HEALTHCHECK).
#
#   docker compose -f docker/compose.yaml up --abort-on-container-exit --exit-code-from learner
#       runs CASSL_PROFILE (default quick) to its report in runs/compose-PROFILE/ (resumes after a kill)
#   docker compose -f docker/compose.yaml run --rm --no-deps learner analyze /work/runs/compose-quick/bags/run
#       runs any `cassl` command in the learner's container
# Settings (environment or an .env file): CASSL_PROFILE, CASSL_ROBOTS (simulated robots, default 1),
# ROS_DOMAIN_ID (default 42), CASSL_RUNS (host folder for the run folders, default ../runs: make it first, owned
# by CASSL_UID), CASSL_UID / CASSL_GID (the user the containers run as, default 1000: e.g. `id -u`, `id -g`),
# CASSL_SUBNET (the link's /24 as its first three numbers, default 10.232.0), CASSL_IMAGE.
name: cassl

x-node: &node
  image: ${CASSL_IMAGE:-cassl}
  shm_size: 1gb              # Fast DDS shared memory between the nodes of one container (16 MB a participant)
  init: true
  user: "${CASSL_UID:-1000}:${CASSL_GID:-1000}"
  volumes:
    - ${CASSL_RUNS:-../runs}:/work/runs
  environment:
    ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-42}

services:
  robot:
    <<: *node
    command: >-
      launch /opt/cassl/config/graphs/cassl.yaml --nodes sim_world --robots ${CASSL_ROBOTS:-1}
      --address ${CASSL_SUBNET:-10.232.0}.2 --peers ${CASSL_SUBNET:-10.232.0}.3 --domain-id ${ROS_DOMAIN_ID:-42}
      --run-dir /work/runs/compose-${CASSL_PROFILE:-quick}-robot
    networks:
      link: {ipv4_address: "${CASSL_SUBNET:-10.232.0}.2"}

  learner:
    <<: *node
    depends_on:
      robot: {condition: service_healthy}
    command: >-
      run --profile ${CASSL_PROFILE:-quick} --skip-nodes sim_world --robots ${CASSL_ROBOTS:-1}
      --address ${CASSL_SUBNET:-10.232.0}.3 --peers ${CASSL_SUBNET:-10.232.0}.2 --domain-id ${ROS_DOMAIN_ID:-42}
      --run-dir /work/runs/compose-${CASSL_PROFILE:-quick}
    networks:
      link: {ipv4_address: "${CASSL_SUBNET:-10.232.0}.3"}

networks:
  link:
    internal: true           # no gateway: nothing the services send leaves this network
    ipam:
      config:
        - subnet: "${CASSL_SUBNET:-10.232.0}.0/24"
