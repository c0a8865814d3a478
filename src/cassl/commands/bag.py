"""Inspect bags (`cassl bag info BAG...`), compare two runs' trials field by field (`cassl bag diff A B`), or
salvage a bag whose recorder was killed or whose storage file is damaged into a complete one
(`cassl bag recover BAG`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from cassl_base.errors import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="bag_command", required=True, metavar="ACTION")
    info = sub.add_parser("info", help="topics, types and message counts")
    info.add_argument("bags", type=Path, nargs="+")
    diff = sub.add_parser("diff", help="compare two runs' trials field by field (all but durations, stamp, "
                          "session and robot); exit 1 when they differ")
    diff.add_argument("a", type=Path, help="a bag (or a run's bags folder: every bag in it)")
    diff.add_argument("b", type=Path, help="the other")
    recover = sub.add_parser("recover", help="write the readable messages of a killed or damaged bag to a new bag")
    recover.add_argument("bag", type=Path)
    recover.add_argument("-o", "--output", type=Path, help="new bag (default: BAG-recovered)")


def run(args: argparse.Namespace) -> int:
    if args.bag_command == "diff":
        from cassl.bag.diff import diff_trials

        lines = diff_trials(_bags(args.a), _bags(args.b))
        print("\n".join(lines) if lines else "the trials agree field by field")
        return 1 if lines else 0
    if args.bag_command == "recover":
        from cassl.bag.recover import recover_bag

        output, counts = recover_bag(args.bag, args.output)
        print(f"recovered {sum(counts.values())} messages into {output}")
        for topic, count in counts.items():
            print(f"  {topic:48s} {count}")
        return 0
    from rosbags.highlevel import AnyReader, AnyReaderError

    from cassl.bag.trials import check_bags
    from cassl.bag.typestore import cassl_typestore

    check_bags(args.bags)
    try:
        with AnyReader(args.bags, default_typestore=cassl_typestore()) as reader:
            print(f"{len(args.bags)} bag(s), {reader.message_count} messages, {reader.duration / 1e9:.1f} s")
            for conn in reader.connections:
                print(f"  {conn.topic:48s} {conn.msgtype:36s} {conn.msgcount}")
    except (AnyReaderError, OSError) as exc:
        raise ConfigError(f"cannot read {', '.join(map(str, args.bags))}: {exc} (try `cassl bag recover`)") from None
    return 0


def _bags(path: Path) -> list[Path]:
    """A bag, or every bag in a folder of bags (a run's bags/)."""
    if path.is_dir() and not (path / "metadata.yaml").exists():
        bags = sorted(p.parent for p in path.glob("*/metadata.yaml"))
        if not bags:
            raise ConfigError(f"{path} is neither a bag nor a folder of bags")
        return bags
    return [path]
