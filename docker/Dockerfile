# The CASSL graph in a container: `docker/build.sh`, then
#   docker run --rm --shm-size=1g -v "$PWD:/work" cassl demo      (or run, launch GRAPH, analyze BAGS, ...)
# or docker/compose.yaml: the graph split between a robot and a learner container.
# Fast DDS moves images through shared memory: the default 64 MB /dev/shm is too small for a whole graph.
# BASE is any Debian 12 image with Python 3.11 (the ROS 2 Jazzy wheels are built for it).
ARG BASE=debian:bookworm-slim
FROM ${BASE}

RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      python3 python3-venv python3-dev cmake ninja-build g++ libegl1 libegl-mesa0 libgl1-mesa-dri ca-certificates \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /opt/cassl
# The dependencies first, in a layer of their own that a change to the code does not rebuild.
# docker/wheels/ may hold wheels to prefer over the index (build.sh puts the CPU torch wheel there when it has one;
# in the repository it holds only its README, so a plain `docker build -f docker/Dockerfile .` finds it too).
COPY requirements.lock /opt/cassl/
COPY scripts /opt/cassl/scripts
COPY control_msgs /opt/cassl/control_msgs
COPY robotiq_3f_interfaces /opt/cassl/robotiq_3f_interfaces
COPY tf2_msgs /opt/cassl/tf2_msgs
COPY cassl_msgs /opt/cassl/cassl_msgs
COPY docker/wheels /opt/cassl/docker/wheels
RUN PIP_FIND_LINKS=/opt/cassl/docker/wheels scripts/setup.sh --dependencies && rm -rf build /root/.cache
COPY . /opt/cassl
RUN scripts/setup.sh && rm -rf build /root/.cache

ENV ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
WORKDIR /work
ENTRYPOINT ["/opt/cassl/scripts/cassl"]
CMD ["--help"]
