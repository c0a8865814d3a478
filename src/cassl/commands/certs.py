"""Make the credentials of a TLS link between the hosts of a split graph (docs/hosts.md).

`cassl certs DIR --hosts robot,learner` makes a certificate authority in DIR/ca (once: run again to add
hosts; its key, DIR/ca/ca.key, stays where it is made) and, for each host, DIR/HOST with ca.pem, cert.pem and
key.pem: copy that folder to the host and give it to `--tls` there.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from cassl.cli import integer
from cassl.launch.split import names
from cassl.launch.tls import make_credentials
from cassl_base.errors import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("folder", type=Path, help="where the CA and the hosts' folders go")
    parser.add_argument("--hosts", type=names, required=True, help="host names, comma-separated")
    parser.add_argument("--days", type=integer(1, what="a number of days, at least 1"), default=365,
                        help="validity of the certificates (default 365)")


def run(args: argparse.Namespace) -> int:
    bad = [host for host in args.hosts if not re.fullmatch(r"[A-Za-z0-9_-]+", host) or host == "ca"]
    if bad:
        raise ConfigError(f"--hosts: {', '.join(bad)}: a host name is letters, digits, '_' and '-' (not 'ca')")
    for folder in make_credentials(args.folder, args.hosts, args.days):
        print(f"{folder}: ca.pem, cert.pem, key.pem (give this folder to --tls on host {folder.name})")
    return 0
