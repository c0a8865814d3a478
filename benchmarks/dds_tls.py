"""Who receives a topic over Fast DDS's TCP transport with TLS: the check behind docs/hosts.md, printed as JSON.

Three hosts (network namespaces, cassl.launch.netns). A publisher of /cassl/trials listens with TLS on host 0,
with a certificate from a CA made here (openssl); subscribers connect to it as TCP clients (Fast DDS 2.14
loses both directions when two participants each name the other as an initial peer, so each pair has one
client and one server). Each subscriber counts what it receives in --seconds:
  same_host, other_host  TLS with a certificate of the CA, verifying the server against the CA
  plain_tcp              no TLS
  distrusts_server       TLS with a certificate of another CA, verifying the server against that CA
  foreign_cert           TLS with a certificate of another CA, verifying the server against the right CA
                         (a client that has the CA's public certificate, which is no secret, but no key of it)
What was found (Jazzy's Fast DDS 2.14.5): the TLS server never checks the client's certificate (the accepting
socket does its handshake before the transport's verify_mode is applied to it), so foreign_cert receives as much
as the participants with credentials; only a client that checks the server can refuse a server. Needs root.

Usage: python benchmarks/dds_tls.py [--seconds 12]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

from cassl.launch.netns import NetnsHosts

PORT = 7600
PARTICIPANT = textwrap.dedent("""\
    import sys, time, rclpy
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node(sys.argv[1])
    end, got = time.time() + float(sys.argv[3]), []
    if sys.argv[2] == "pub":
        pub = node.create_publisher(String, "/cassl/trials", 10)
        while time.time() < end:
            pub.publish(String(data="trial"))
            rclpy.spin_once(node, timeout_sec=0.2)
    else:
        node.create_subscription(String, "/cassl/trials", lambda m: got.append(m), 10)
        while time.time() < end:
            rclpy.spin_once(node, timeout_sec=0.2)
        print(len(got))
""")


def openssl(*args: str) -> None:
    subprocess.run(["openssl", *args], check=True, capture_output=True)


def credentials(folder: Path, name: str, ca: str) -> None:
    """A key and a certificate for `name`, signed by the CA `ca` (made when missing)."""
    if not (folder / f"{ca}.pem").exists():
        openssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2", "-subj", f"/CN={ca}",
                "-keyout", str(folder / f"{ca}.key"), "-out", str(folder / f"{ca}.pem"))
    openssl("req", "-newkey", "rsa:2048", "-nodes", "-subj", f"/CN={name}", "-keyout", str(folder / f"{name}.key"),
            "-out", str(folder / f"{name}.csr"))
    openssl("x509", "-req", "-days", "2", "-in", str(folder / f"{name}.csr"), "-CA", str(folder / f"{ca}.pem"),
            "-CAkey", str(folder / f"{ca}.key"), "-CAcreateserial", "-out", str(folder / f"{name}.pem"))


def profile(folder: Path, name: str, address: str, port: int, server: str | None, cert: str | None,
            trust: str | None) -> Path:
    """A Fast DDS profile: TCPv4 (TLS when `cert`) listening on `port`, a client of `server` when given."""
    tls = "" if cert is None else f"""
      <tls><private_key_file>{folder}/{cert}.key</private_key_file>
        <cert_chain_file>{folder}/{cert}.pem</cert_chain_file>
        <verify_file>{folder}/{trust}.pem</verify_file>
        <verify_mode><verify>VERIFY_PEER</verify><verify>VERIFY_FAIL_IF_NO_PEER_CERT</verify></verify_mode>
        <options><option>DEFAULT_WORKAROUNDS</option><option>NO_SSLV2</option><option>NO_SSLV3</option>
          <option>NO_TLSV1</option><option>NO_TLSV1_1</option></options></tls>"""
    peers = "" if server is None else f"""<initialPeersList><locator><tcpv4><address>{server}</address>
        <physical_port>{PORT}</physical_port></tcpv4></locator></initialPeersList>"""
    path = folder / f"{name}.xml"
    path.write_text(f"""<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors><transport_descriptor><transport_id>tcp</transport_id><type>TCPv4</type>
    <interfaceWhiteList><address>{address}</address></interfaceWhiteList>
    <listening_ports><port>{port}</port></listening_ports>{tls}
  </transport_descriptor></transport_descriptors>
  <participant profile_name="{name}" is_default_profile="true"><rtps>
    <userTransports><transport_id>tcp</transport_id></userTransports>
    <useBuiltinTransports>false</useBuiltinTransports><builtin>{peers}</builtin>
  </rtps></participant>
</profiles>
""")
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=12.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp, NetnsHosts(3, 230, f"tls{os.getpid()}") as hosts:
        folder = Path(tmp)
        (folder / "participant.py").write_text(PARTICIPANT)
        credentials(folder, "member", "cassl_ca")
        credentials(folder, "stranger", "other_ca")
        a, b, c = hosts.addresses
        subscribers = {  # name: (host, address, port, cert, trust)
            "same_host": (0, a, PORT + 1, "member", "cassl_ca"),
            "other_host": (1, b, PORT + 2, "member", "cassl_ca"),
            "plain_tcp": (2, c, PORT + 3, None, None),
            "distrusts_server": (2, c, PORT + 4, "stranger", "other_ca"),
            "foreign_cert": (2, c, PORT + 5, "stranger", "cassl_ca"),
        }

        def start(name: str, host: int, xml: Path, role: str, seconds: float) -> subprocess.Popen:
            env = dict(os.environ, ROS_DOMAIN_ID="230", ROS_AUTOMATIC_DISCOVERY_RANGE="SYSTEM_DEFAULT",
                       FASTRTPS_DEFAULT_PROFILES_FILE=str(xml))
            return subprocess.Popen(hosts.command(host, [sys.executable, str(folder / "participant.py"), name, role,
                                                         str(seconds)]),
                                    env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)

        publisher = start("publisher", 0, profile(folder, "publisher", a, PORT, None, "member", "cassl_ca"), "pub",
                          args.seconds + 4)
        running = {name: start(name, host, profile(folder, name, address, port, a, cert, trust), "sub", args.seconds)
                   for name, (host, address, port, cert, trust) in subscribers.items()}
        # the count is the last line (Fast DDS logs its errors to stdout too)
        received = {name: int((p.communicate(timeout=args.seconds + 60)[0].strip().splitlines() or ["-1"])[-1])
                    for name, p in running.items()}
        publisher.wait(60)
    print(json.dumps({"seconds": args.seconds, "received": received}, indent=2))


if __name__ == "__main__":
    main()
