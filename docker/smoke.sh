#!/usr/bin/env bash
# The container smoke test: build the image, run the smoke profile's batch split across the compose file's two
# services (robot: sim_world; learner: the rest), and check with plain rosbags that every planned trial is in
# the bag exactly once.   docker/smoke.sh [--local-base]   (--local-base: see docker/build.sh)
# The Docker engine: docker/engine.sh (the one at $DOCKER_HOST, else one of its own).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
T0=$SECONDS
source "$ROOT/docker/engine.sh"
export CASSL_PROFILE=smoke CASSL_RUNS="$STATE/runs" ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
RUN="$CASSL_RUNS/compose-smoke"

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
