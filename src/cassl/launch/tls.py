"""TLS links between the hosts of a split graph: the credentials, and each node's Fast DDS profile.

Jazzy's Fast DDS checks certificates only on the connecting side of a TCP link (docs/hosts.md). So the host
that runs the orchestrator (the learner) connects out and listens on no address of the link: its nodes, the
trial records among them, are reachable from no other host, and each connection it opens checks the other
end's certificate against the CA. Every other host (a robot) listens on the link, one TCP port per node
(`node_port`); Fast DDS does not check who connects there, so restrict those ports to the learner's address
(docs/hosts.md). Nodes on one host talk over shared memory and loopback UDP, as on one machine.
"""

from __future__ import annotations

import dataclasses
import ssl
import subprocess
from pathlib import Path

from cassl.launch.graph import Graph
from cassl_base.errors import ConfigError

CREDENTIALS = ("ca.pem", "cert.pem", "key.pem")  # what a host's folder holds: the CA's certificate, its own
PORTS_PER_DOMAIN = 32


def node_port(domain: int, index: int) -> int:
    """The TCP port of the graph's node number `index` (in file order, robots expanded) on a listening host."""
    if not 0 <= index < PORTS_PER_DOMAIN:
        raise ConfigError(f"a TLS link serves graphs of at most {PORTS_PER_DOMAIN} nodes")
    return 20000 + PORTS_PER_DOMAIN * domain + index


def _openssl(*args: str) -> None:
    done = subprocess.run(["openssl", *args], capture_output=True, text=True)
    if done.returncode != 0:
        raise ConfigError(f"openssl {args[0]}: {done.stderr.strip().splitlines()[-1]}")


def make_credentials(folder: Path, hosts: list[str], days: int = 365) -> list[Path]:
    """A CA in folder/ca (made once, reused to add hosts) and, per host, folder/HOST with CREDENTIALS."""
    ca = folder / "ca"
    ca.mkdir(parents=True, exist_ok=True)
    if not (ca / "ca.pem").is_file():
        _openssl("req", "-x509", "-newkey", "rsa:3072", "-nodes", "-days", str(days), "-subj", "/CN=cassl-ca",
                 "-keyout", str(ca / "ca.key"), "-out", str(ca / "ca.pem"))
        (ca / "ca.key").chmod(0o600)
    made = []
    for host in hosts:
        out = folder / host
        out.mkdir(exist_ok=True)
        _openssl("req", "-newkey", "rsa:3072", "-nodes", "-subj", f"/CN=cassl-{host}", "-keyout",
                 str(out / "key.pem"), "-out", str(out / "cert.csr"))
        _openssl("x509", "-req", "-days", str(days), "-in", str(out / "cert.csr"), "-CA", str(ca / "ca.pem"),
                 "-CAkey", str(ca / "ca.key"), "-CAcreateserial", "-out", str(out / "cert.pem"))
        (out / "key.pem").chmod(0o600)
        (out / "cert.csr").unlink()
        (out / "ca.pem").write_bytes((ca / "ca.pem").read_bytes())
        made.append(out)
    return made


def check_credentials(folder: Path) -> Path:
    """The host's credentials folder, or ConfigError: Fast DDS would silently fall back to plain TCP."""
    missing = [name for name in CREDENTIALS if not (folder / name).is_file()]
    if missing:
        raise ConfigError(f"--tls {folder}: no {', '.join(missing)} (make them with `cassl certs`)")
    context = ssl.SSLContext(ssl.PROTOCOL_TLS_CLIENT)
    try:
        context.load_verify_locations(folder / "ca.pem")
        context.load_cert_chain(folder / "cert.pem", folder / "key.pem")
    except (ssl.SSLError, ValueError) as exc:
        raise ConfigError(f"--tls {folder}: the certificate, its key or the CA does not load ({exc})") from None
    _openssl("verify", "-CAfile", str(folder / "ca.pem"), str(folder / "cert.pem"))
    return folder.resolve()


def with_profiles(graph: Graph, part: Graph, address: str, peers: tuple[str, ...], credentials: Path,
                  domain: int, out: Path) -> Graph:
    """`part` (this host's nodes of `graph`) with each node's profile for a TLS link in its environment."""
    index = {n.name: i for i, n in enumerate(graph.nodes)}
    ours = {n.name for n in part.nodes}
    connects = any(n.node == "orchestrator" for n in part.nodes)
    remote = [(peer, node_port(domain, index[n.name])) for n in graph.nodes if n.name not in ours for peer in peers]
    out.mkdir(parents=True, exist_ok=True)
    nodes = []
    for spec in part.nodes:
        path = out / f"{spec.name}.xml"
        port = None if connects else node_port(domain, index[spec.name])
        path.write_text(node_profile(address, port, remote if connects else [], credentials))
        nodes.append(dataclasses.replace(spec, environment={"FASTRTPS_DEFAULT_PROFILES_FILE": str(path)}))
    return dataclasses.replace(part, nodes=tuple(nodes))


def node_profile(address: str, port: int | None, remote: list[tuple[str, int]], credentials: Path) -> str:
    """A node's Fast DDS profile: listening on `port` (None: connecting to the `remote` listeners only)."""
    listening = "" if port is None else f"<listening_ports><port>{port}</port></listening_ports>"
    peers = "".join(f"<locator><tcpv4><address>{a}</address><physical_port>{p}</physical_port></tcpv4></locator>"
                    for a, p in remote)
    return f"""<?xml version="1.0" encoding="UTF-8" ?>
<!-- A node's profile on a TLS link (cassl.launch.tls): shared memory and loopback UDP on this host, TCP with TLS
     through the link's interface ({"listening on port " + str(port) if port else "connecting out only"}). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>cassl_shm</transport_id>
      <type>SHM</type>
      <segment_size>16777216</segment_size>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>cassl_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      <maxInitialPeersRange>32</maxInitialPeersRange>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>cassl_tls_link</transport_id>
      <type>TCPv4</type>
      <interfaceWhiteList><address>{address}</address></interfaceWhiteList>
      {listening}
      <tls>
        <private_key_file>{credentials / "key.pem"}</private_key_file>
        <cert_chain_file>{credentials / "cert.pem"}</cert_chain_file>
        <verify_file>{credentials / "ca.pem"}</verify_file>
        <verify_mode><verify>VERIFY_PEER</verify></verify_mode>
        <options>
          <option>DEFAULT_WORKAROUNDS</option><option>NO_SSLV2</option><option>NO_SSLV3</option>
          <option>NO_TLSV1</option><option>NO_TLSV1_1</option>
        </options>
      </tls>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="cassl_tls_link" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>cassl_shm</transport_id>
        <transport_id>cassl_udp_loopback</transport_id>
        <transport_id>cassl_tls_link</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>{peers}
        </initialPeersList>
      </builtin>
    </rtps>
  </participant>
</profiles>
"""
