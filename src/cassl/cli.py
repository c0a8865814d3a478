"""The `cassl` command line: `cassl COMMAND --help` for each command."""

from __future__ import annotations

import argparse
import importlib
import math
import os
import sys
from collections.abc import Callable, Sequence
from importlib.metadata import version

from cassl_base.errors import ConfigError

COMMANDS = {
    "run": ("cassl.commands.run", "run or resume the whole experiment (Algorithm 1) through the node graph"),
    "collect": ("cassl.commands.collect", "collect a profile's quasi-random batch through the node graph"),
    "study": ("cassl.commands.study", "run or resume the study: every method and replicate, paired evaluation"),
    "evaluate": ("cassl.commands.evaluate", "evaluate a checkpoint on the profile's test sets through the graph"),
    "launch": ("cassl.commands.launch", "start a node graph from a YAML file"),
    "certs": ("cassl.commands.certs", "make the credentials of a TLS link between the hosts of a split graph"),
    "demo": ("cassl.commands.demo", "run the backbone demo graph, record it and read the bag back"),
    "bag": ("cassl.commands.bag", "inspect or recover rosbag2 bags"),
    "watch": ("cassl.commands.watch", "print a running graph's trials as they are recorded"),
    "health": ("cassl.commands.health", "exit 0 when every node of the running graphs is discovered (HEALTHCHECK)"),
    "nodes": ("cassl.commands.nodes", "list the nodes the launcher can start"),
    "curriculum": ("cassl.commands.curriculum", "rank the controls by Eqn. 2 from sensitivity indices (JSON)"),
    "analyze": ("cassl.commands.analyze", "sensitivity indices and curriculum from the trial records in bags"),
    "train": ("cassl.commands.train", "train a policy checkpoint on the trial records in bags"),
    "replay": ("cassl.commands.replay", "publish a bag's camera topics back into the graph"),
    "placement": ("cassl.commands.placement", "answer the placement step at the console (a real robot)"),
    "report": ("cassl.commands.report", "tables and figures of a run folder (report.md, report.json, PNGs)"),
}


def integer(low: int, high: int | None = None, what: str = "") -> Callable[[str], int]:
    """An argparse type: an integer in low..high (high None: no bound), said as `what` in the error if given."""
    allowed = what or (f"an integer {low}..{high}" if high is not None else f"an integer of at least {low}")

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"takes {allowed}, not '{text}'")
        return value

    return parse


def positive(text: str) -> float:
    """An argparse type: a finite number above 0."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"takes a number above 0, not '{text}'")
    return value


# ROS_DOMAIN_ID: 0..232 (Fast DDS's ports for domain 233 and above are past 65535); the type of every command's
# --domain-id (launch, run, collect, study, evaluate, demo, watch).
DOMAIN_IDS = range(0, 233)
domain_id = integer(DOMAIN_IDS[0], DOMAIN_IDS[-1], what=f"a ROS domain id {DOMAIN_IDS[0]}..{DOMAIN_IDS[-1]}")


def env_domain_id() -> int:
    """$ROS_DOMAIN_ID, else 0; ConfigError when it is not a domain id."""
    text = os.environ.get("ROS_DOMAIN_ID", "0")
    try:
        return domain_id(text)
    except argparse.ArgumentTypeError:
        raise ConfigError(f"$ROS_DOMAIN_ID must be a ROS domain id {DOMAIN_IDS[0]}..{DOMAIN_IDS[-1]}, "
                          f"not '{text}'") from None


class Parser(argparse.ArgumentParser):
    """A parser whose errors are one line (`cassl COMMAND: error: ...`, exit 2) rather than the usage and the error."""

    def error(self, message: str):
        raise UsageError(f"{self.prog}: error: {message} (`{self.prog} --help` lists the arguments)")


class UsageError(Exception):
    """Bad arguments, said in one line: main prints it and exits 2."""


class DefaultsFormatter(argparse.HelpFormatter):
    """Help that ends each option's text with its default, unless it has none or the text already gives it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if not action.option_strings or action.default in (None, argparse.SUPPRESS) or action.default is False \
                or "default" in text:
            return text
        return f"{text} (default: %(default)s)"


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser with every command listed and `command`'s arguments: only its module is imported (the
    experiment's pull in torch, SALib and matplotlib: seconds a `cassl launch` or `cassl bag` need not pay)."""
    parser = Parser(prog="cassl", description="CASSL grasp learning on a ROS 2 node graph.")
    parser.add_argument("--version", action="version", version=f"cassl {version('cassl')}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, summary) in COMMANDS.items():
        if name == command:
            imported = importlib.import_module(module)
            imported.add_arguments(sub.add_parser(name, help=summary, description=imported.__doc__,
                                                  formatter_class=DefaultsFormatter))
        else:
            sub.add_parser(name, help=summary, add_help=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in argv if not a.startswith("-")), None)  # `cassl` takes no option but --help, --version
    try:
        args = build_parser(command).parse_args(argv)
    except UsageError as exc:
        print(exc, file=sys.stderr)
        return 2
    try:
        return importlib.import_module(COMMANDS[args.command][0]).run(args)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.filename is None:  # not a path the command was given or makes: a fault to see whole
            raise
        print(f"error: {exc.filename}: {exc.strerror}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
