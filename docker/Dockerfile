# The CASSL graph in a container: `docker/build.sh` (or `docker build -f docker/Dockerfile .`), then
#   docker run --rm --shm-size=1g --user "$(id -u):$(id -g)" -v "$PWD:/work" cassl demo   (or run, launch GRAPH, ...)
# or docker/compose.yaml: the graph split between a robot and a learner container.
# Fast DDS moves images through shared memory: the default 64 MB /dev/shm is too small for a whole graph.
# BASE is any Debian 12 image with Python 3.11 (the ROS 2 Jazzy wheels are built for it).
# Two stages: `build` has the compilers and headers that make the interface packages and the virtual environment;
# the image keeps only that environment and the libraries it runs on, and runs as a user of its own.
ARG BASE=debian:bookworm-slim

FROM ${BASE} AS build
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
RUN PIP_FIND_LINKS=/opt/cassl/docker/wheels scripts/setup.sh --dependencies
COPY . /opt/cassl
RUN scripts/setup.sh && .venv/bin/python -m compileall -q src \
 && rm -rf build docker/wheels/*.whl .venv/pip-*.log

FROM ${BASE}
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      python3 libegl1 libegl-mesa0 libgl1-mesa-dri ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --uid 1000 --create-home cassl && chmod 1777 /home/cassl
COPY --from=build /opt/cassl /opt/cassl
# HOME is writable by any user id given with --user, so that the files written into a bind-mounted checkout
# belong to whoever runs the container.
ENV PATH=/opt/cassl/.venv/bin:$PATH HOME=/home/cassl ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
USER cassl
WORKDIR /work
# Healthy while every node of the graph the container runs is discovered over DDS (`cassl health`).
HEALTHCHECK --interval=10s --timeout=30s --start-period=120s --retries=3 CMD ["cassl", "health"]
ENTRYPOINT ["cassl"]
CMD ["--help"]
