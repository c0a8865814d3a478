"""Hosts on one machine for a split graph: Linux network namespaces joined by veth pairs to one bridge.

Each host is a namespace with its own loopback and one interface, `eth0`, at 10.231.SUBNET.(i+1)/24; the
bridge lives in a namespace of its own, so no host and no packet reaches the machine's own interfaces.
Commands run in a host with `ip netns exec` (`NetnsHosts.command`). Needs root (CAP_NET_ADMIN); `available()`
says why not when it cannot be used. Used by the split-graph test and benchmarks/hosts.py.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path


def _ip(*args: str, netns: str | None = None) -> None:
    command = ["ip", *(["-n", netns] if netns else []), *args]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)}: {done.stderr.strip()}")


def available() -> str | None:
    """None when network namespaces can be made here, else the one-line reason why not."""
    name = f"cassl-probe-{os.getpid()}"
    try:
        _ip("netns", "add", name)
    except FileNotFoundError:
        return "no `ip` command (iproute2)"
    except RuntimeError as exc:
        return f"cannot make a network namespace: {exc}"
    _ip("netns", "del", name)
    return None


class NetnsHosts:
    """`count` hosts in network namespaces on subnet 10.231.`subnet`.0/24, removed on exit."""

    def __init__(self, count: int, subnet: int, tag: str) -> None:
        if not 2 <= count <= 8 or not 0 <= subnet <= 255:
            raise ValueError("2 to 8 hosts, on a subnet number 0..255")
        self.tag = tag
        self.names = [f"cassl-{tag}-{i}" for i in range(count)]
        self.addresses = [f"10.231.{subnet}.{i + 1}" for i in range(count)]
        self.switch = f"cassl-{tag}-switch"

    def __enter__(self) -> "NetnsHosts":
        try:
            _ip("netns", "add", self.switch)
            _ip("link", "add", "br0", "type", "bridge", netns=self.switch)
            _ip("link", "set", "br0", "up", netns=self.switch)
            for i, (name, address) in enumerate(zip(self.names, self.addresses)):
                _ip("netns", "add", name)
                _ip("link", "add", "eth0", "netns", name, "type", "veth", "peer", "name", f"port{i}",
                    "netns", self.switch)
                _ip("link", "set", f"port{i}", "master", "br0", "up", netns=self.switch)
                _ip("addr", "add", f"{address}/24", "dev", "eth0", netns=name)
                _ip("link", "set", "eth0", "up", netns=name)
                _ip("link", "set", "lo", "up", netns=name)
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *_exc) -> None:
        for name in (*self.names, self.switch):
            if Path("/run/netns", name).exists():
                subprocess.run(["ip", "netns", "del", name], capture_output=True)

    def command(self, host: int, argv: list[str]) -> list[str]:
        """`argv` run in host number `host`."""
        return ["ip", "netns", "exec", self.names[host], *argv]
