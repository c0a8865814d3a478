# Sourced by docker/build.sh and docker/fresh_install.sh.
# local_base IMAGE PACKAGES TARBALL: a minbase Debian 12 image named IMAGE with PACKAGES (comma-separated) built
# here with mmdebstrap, for machines with no registry access, unless IMAGE exists; the tarball is kept as a cache.
# The host's extra CA certificates (/usr/local/share/ca-certificates) go into it when present.
local_base() {
  local image="$1" packages="$2" tarball="$3" hook=()
  docker image inspect "$image" >/dev/null 2>&1 && return 0
  if [ ! -f "$tarball" ]; then
    mkdir -p "$(dirname "$tarball")"
    if compgen -G "/usr/local/share/ca-certificates/*.crt" >/dev/null; then
      hook=(--customize-hook='mkdir -p "$1/usr/local/share/ca-certificates"
                              cp /usr/local/share/ca-certificates/*.crt "$1/usr/local/share/ca-certificates/"
                              chroot "$1" update-ca-certificates')
    fi
    mmdebstrap --variant=minbase --format=tar --include="$packages" "${hook[@]}" bookworm "$tarball.part"
    mv "$tarball.part" "$tarball"
  fi
  docker import "$tarball" "$image"
}
