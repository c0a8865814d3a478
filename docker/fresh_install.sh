#!/usr/bin/env bash
# The install from nothing, in a bare Debian 12 container:   docker/fresh_install.sh [pytest arguments]
# The container is a minbase bookworm with only python3 and CA certificates (mmdebstrap: no pip, no venv module,
# no headers, no compilers) and no pip configuration (no pip.conf, no PIP_* variables, no local wheels). A clean
# clone of this checkout's HEAD is copied in, `scripts/setup.sh` installs the Debian packages and every Python
# package from the network, then `scripts/test` runs the tests given (default: the codes against the interfaces,
# the network, the sim's core and its node over DDS). Printed: each step's time, the Debian packages setup.sh
# installed, the packages beyond the lock that pip chose (torch's own dependencies), the venv's size and the bytes
# the container received (apt and pip together).   The Docker engine: docker/engine.sh.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/docker/engine.sh"
source "$ROOT/docker/local_base.sh"
IMAGE=localhost/cassl-fresh:bookworm
TESTS=("$@")
[ ${#TESTS[@]} -gt 0 ] || TESTS=(tests/foundation/test_codes.py tests/learner/test_network.py tests/sim/test_core.py
                                 tests/sim/test_nodes.py)

local_base "$IMAGE" python3,ca-certificates "$STATE/cassl-fresh.tar"

clone="$STATE/fresh-clone"
rm -rf "$clone"
git clone -q "$ROOT" "$clone"
echo "[fresh] $(git -C "$clone" log -1 --format='%h %s' | cut -c1-100)"
docker run --rm --shm-size=1g -v "$clone:/src:ro" -e TESTS="${TESTS[*]}" "$IMAGE" bash -c '
  set -euo pipefail
  rx() { cat /sys/class/net/eth0/statistics/rx_bytes; }
  before=$(rx); t0=$SECONDS
  cp -a /src /opt/cassl && cd /opt/cassl
  dpkg-query -W -f "\${Package}\n" | sort > /tmp/before
  scripts/setup.sh
  t1=$SECONDS
  echo "[fresh] setup.sh: $((t1 - t0)) s, $(( ($(rx) - before) / 1000000 )) MB received, venv $(du -sm .venv | cut -f1) MB"
  dpkg-query -W -f "\${Package}\n" | sort | comm -13 /tmp/before - | wc -l \
    | sed "s/^/[fresh] Debian packages installed (with their dependencies): /"
  .venv/bin/python - <<"PY"
import importlib.metadata as md, re
norm = lambda name: re.sub(r"[-_.]+", "-", name).lower()
ours = {"cassl", "pip", "setuptools"}
lock = {norm(line.split("==")[0]) for line in open("requirements.lock") if "==" in line} | ours
extra = sorted("%s==%s" % (d.metadata["Name"], d.version) for d in md.distributions()
               if d.read_text("INSTALLER") and norm(d.metadata["Name"]) not in lock)  # installed by pip, not parts inside another wheel
print("[fresh] beyond the lock (pip chose them):", ", ".join(extra) or "nothing")
PY
  scripts/test -q -p no:cacheprovider $TESTS 2>&1 | grep -E "passed|failed|error" | tail -3
  echo "[fresh] tests: $((SECONDS - t1)) s"
'
