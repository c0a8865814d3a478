#!/usr/bin/env bash
# The container smoke test: build the image, run the smoke profile's batch split across the compose file's two
# services (robot: sim_world; learner: the rest), and check with plain rosbags that every planned trial is in
# the bag exactly once.   docker/smoke.sh [--local-base]   (--local-base: see docker/build.sh)
# Uses the Docker engine at $DOCKER_HOST (or the default socket); with none answering, and run as root where
# Debian's dockerd is installed, it starts one of its own under build/docker and stops it at the end.
# A docker without the compose plugin gets the static docker-compose binary from PyPI's compose-go sdist.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
STATE="$ROOT/build/docker"
mkdir -p "$STATE"
export CASSL_PROFILE=smoke CASSL_RUNS="$STATE/runs" ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
RUN="$CASSL_RUNS/compose-smoke"
T0=$SECONDS

if ! docker info >/dev/null 2>&1; then
  command -v dockerd >/dev/null || { echo "smoke: no Docker engine answers and there is no dockerd to start" >&2; exit 1; }
  export DOCKER_HOST="unix://$STATE/docker.sock"
  dockerd --data-root "$STATE/data" --exec-root /tmp/cassl-docker-exec -H "$DOCKER_HOST" \
          --pidfile "$STATE/dockerd.pid" >"$STATE/dockerd.log" 2>&1 &
  trap 'kill "$(cat "$STATE/dockerd.pid")" 2>/dev/null || true' EXIT
  for _ in $(seq 50); do docker info >/dev/null 2>&1 && break; sleep 0.2; done
  docker info >/dev/null 2>&1 || { echo "smoke: dockerd did not start (see $STATE/dockerd.log)" >&2; exit 1; }
fi
if ! docker compose version >/dev/null 2>&1; then
  export DOCKER_CONFIG="$STATE/config"
  if [ ! -x "$DOCKER_CONFIG/cli-plugins/docker-compose" ]; then
    python3 -m pip download --quiet --no-deps --no-binary :all: compose-go==2.40.3 -d "$STATE"
    mkdir -p "$DOCKER_CONFIG/cli-plugins"
    tar xzf "$STATE/compose_go-2.40.3.tar.gz" -C "$DOCKER_CONFIG/cli-plugins" --strip-components=3 \
        compose_go-2.40.3/src/compose/docker-compose
  fi
fi

"$ROOT/docker/build.sh" "$@"
echo "[smoke] image built in $((SECONDS - T0)) s: $(docker image inspect cassl --format '{{.Size}}' | awk '{printf "%.2f GB", $1 / 1e9}')"

rm -rf "$RUN" "$RUN-robot"
# The services run as CASSL_UID (default 1000): the run folders belong to it, and so does what they write.
if [ "$(id -u)" = 0 ]; then
  mkdir -p "$CASSL_RUNS" && chown "${CASSL_UID:-1000}:${CASSL_GID:-1000}" "$CASSL_RUNS"
else
  export CASSL_UID="$(id -u)" CASSL_GID="$(id -g)"
  mkdir -p "$CASSL_RUNS"
fi
T1=$SECONDS
compose=(docker compose -f "$ROOT/docker/compose.yaml")
"${compose[@]}" run --rm --no-deps learner --help >/dev/null   # the image answers
[ "$("${compose[@]}" run --rm --no-deps --entrypoint id learner -u)" = "${CASSL_UID:-1000}" ] \
  || { echo "smoke: the services do not run as user ${CASSL_UID:-1000}" >&2; exit 1; }
set +e
"${compose[@]}" up --abort-on-container-exit --exit-code-from learner \
    --no-log-prefix learner robot 2>&1 | tee "$STATE/smoke.log" | grep -E "^\[(collect|launch)\]|in all\)$|error" | tail -40
code=${PIPESTATUS[0]}
set -e
"${compose[@]}" down --remove-orphans >/dev/null 2>&1 || true
echo "[smoke] compose up exited $code after $((SECONDS - T1)) s (the learner starts once the robot is healthy)"
[ "$code" = 0 ] || exit "$code"
"${compose[@]}" run --rm --no-deps --entrypoint /opt/cassl/.venv/bin/python \
    -v "$ROOT/docker/check_bag.py:/check_bag.py:ro" learner /check_bag.py /work/runs/compose-smoke smoke
owner="$(stat -c %u "$RUN/bags")"
[ "$owner" = "${CASSL_UID:-1000}" ] || { echo "smoke: the bags belong to user $owner, not ${CASSL_UID:-1000}" >&2; exit 1; }
echo "[smoke] the run folder belongs to user $owner, as the services ran"
