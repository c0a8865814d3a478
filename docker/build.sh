#!/usr/bin/env bash
# Build the `cassl` image: docker/build.sh [--local-base] [--tag NAME] [-- extra docker build args]
#   --local-base   build the Debian 12 base image here with mmdebstrap (for machines with no registry access);
#                  the host's extra CA certificates (/usr/local/share/ca-certificates) go into it when present.
# A CPU torch wheel found in $TORCH_WHEEL_DIR (default /opt/wheels) is used instead of the index's torch.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TAG=cassl
BASE=debian:bookworm-slim
while [ $# -gt 0 ]; do
  case "$1" in
    --local-base) BASE=localhost/cassl-base:bookworm; LOCAL_BASE=1 ;;
    --tag) TAG="$2"; shift ;;
    --) shift; break ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

source "$ROOT/docker/local_base.sh"
if [ "${LOCAL_BASE:-0}" = 1 ]; then local_base "$BASE" ca-certificates "$ROOT/build/cassl-base.tar"; fi

mkdir -p "$ROOT/docker/wheels"
cp -n "${TORCH_WHEEL_DIR:-/opt/wheels}"/torch-2.13.0+cpu-*.whl "$ROOT/docker/wheels/" 2>/dev/null || true
docker build --build-arg BASE="$BASE" -t "$TAG" -f "$ROOT/docker/Dockerfile" "$@" "$ROOT"
