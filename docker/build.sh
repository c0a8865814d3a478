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

if [ "${LOCAL_BASE:-0}" = 1 ] && ! docker image inspect "$BASE" >/dev/null 2>&1; then
  tarball="$ROOT/build/cassl-base.tar"
  mkdir -p "$ROOT/build"
  if [ ! -f "$tarball" ]; then
    hook=()
    if compgen -G "/usr/local/share/ca-certificates/*.crt" >/dev/null; then
      hook=(--customize-hook='mkdir -p "$1/usr/local/share/ca-certificates"
                              cp /usr/local/share/ca-certificates/*.crt "$1/usr/local/share/ca-certificates/"
                              chroot "$1" update-ca-certificates')
    fi
    mmdebstrap --variant=minbase --format=tar --include=ca-certificates "${hook[@]}" bookworm "$tarball.part"
    mv "$tarball.part" "$tarball"
  fi
  docker import "$tarball" "$BASE"
fi

mkdir -p "$ROOT/docker/wheels"
cp -n "${TORCH_WHEEL_DIR:-/opt/wheels}"/torch-2.13.0+cpu-*.whl "$ROOT/docker/wheels/" 2>/dev/null || true
docker build --build-arg BASE="$BASE" -t "$TAG" -f "$ROOT/docker/Dockerfile" "$@" "$ROOT"
