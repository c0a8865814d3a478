"""Is the graph ready? Exit 0 when every node of every graph launched on this machine (or of RUN_DIR's) is
discovered over DDS, 1 when one is not (each missing node named) or no graph runs: a container's HEALTHCHECK.

Each graph is checked by a DDS participant in its own environment (domain, discovery range, link), as
`ros2 node list` would see it; a graph on a TLS link is not checked (its nodes admit only their own certificates).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

from cassl.launch.health import SHARED_PREFIXES, running_manifests
from cassl_base.errors import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, nargs="?",
                        help="the graph's run folder (default: every graph running here)")
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds to wait for the nodes to be discovered")


def run(args: argparse.Namespace) -> int:
    if args.timeout <= 0:
        raise ConfigError("--timeout must be more than 0 s")
    manifests = running_manifests()
    if args.run_dir is not None:
        if not args.run_dir.is_dir():
            raise ConfigError(f"{args.run_dir}: no such folder")
        manifests = [m for m in manifests if Path(m.run_dir) == args.run_dir.resolve()]
    if not manifests:
        where = f"from {args.run_dir}" if args.run_dir is not None else "on this machine"
        print(f"unhealthy: no graph is running {where}", file=sys.stderr)
        return 1
    healthy = True
    for manifest in manifests:
        if manifest.tls:
            print(f"{manifest.run_dir}: on a TLS link, not checked ({len(manifest.nodes)} nodes)")
            continue
        env = {k: v for k, v in os.environ.items() if not k.startswith(SHARED_PREFIXES)}
        probe = subprocess.run([sys.executable, "-m", "cassl.launch.health", str(manifest.path), str(args.timeout)],
                               env={**env, **manifest.environment}, capture_output=True, text=True)
        missing = probe.stdout.split()
        if probe.returncode == 0:
            print(f"healthy: {manifest.run_dir}: all {len(manifest.nodes)} nodes discovered")
        else:
            healthy = False
            detail = f"not discovered in {args.timeout:g} s: {', '.join(missing)}" if missing else \
                (probe.stderr.strip().splitlines() or [f"the probe exited with {probe.returncode}"])[-1]
            print(f"unhealthy: {manifest.run_dir}: {detail}", file=sys.stderr)
    return 0 if healthy else 1
