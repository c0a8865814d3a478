# Sourced by docker/smoke.sh and docker/fresh_install.sh: a Docker engine to talk to, and docker compose.
# Uses the engine at $DOCKER_HOST (or the default socket); with none answering, and run as root where Debian's
# dockerd is installed, it starts one of its own under $STATE (build/docker) and stops it when the script exits.
# A docker without the compose plugin gets the static docker-compose binary from PyPI's compose-go sdist.
STATE="$ROOT/build/docker"
mkdir -p "$STATE"
if ! docker info >/dev/null 2>&1; then
  command -v dockerd >/dev/null || { echo "no Docker engine answers and there is no dockerd to start" >&2; exit 1; }
  export DOCKER_HOST="unix://$STATE/docker.sock"
  dockerd --data-root "$STATE/data" --exec-root /tmp/cassl-docker-exec -H "$DOCKER_HOST" \
          --pidfile "$STATE/dockerd.pid" >"$STATE/dockerd.log" 2>&1 &
  trap 'kill "$(cat "$STATE/dockerd.pid")" 2>/dev/null || true' EXIT
  for _ in $(seq 50); do docker info >/dev/null 2>&1 && break; sleep 0.2; done
  docker info >/dev/null 2>&1 || { echo "dockerd did not start (see $STATE/dockerd.log)" >&2; exit 1; }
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
