"""`cassl curriculum --indices FILE.json [--order a,b,c,...]`: print the curriculum steps.

Exit codes: 0 on success, 2 with one line on stderr for unreadable or malformed input.
"""
from __future__ import annotations

import argparse
import json
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add this command's arguments to a (sub)parser."""
    parser.add_argument("--indices", required=True,
                        help="JSON with S1, ST and S2 keyed by control name (`cassl analyze --out`), or a run's "
                             "indices.json (its ranking source's indices unless --source says otherwise)")
    parser.add_argument("--source", choices=("trials", "surrogate"),
                        help="which indices of a run's indices.json (default: the source it ranked by)")
    parser.add_argument("--order", help="fixed order overriding Eqn. 2, comma-separated control names")


def run(args: argparse.Namespace) -> int:
    """Rank the controls (or check the fixed order) and print the steps."""
    from .curriculum import fixed_order, rank  # here, not at import: the CLI starts without SALib
    from .sensitivity import Indices

    try:
        with open(args.indices, encoding="utf-8") as f:
            indices = Indices.from_dict(chosen_indices(json.load(f), args.source))
        curriculum = fixed_order(args.order.split(",")) if args.order else rank(indices)
    except OSError as e:
        print(f"cassl curriculum: cannot read {args.indices}: {e.strerror}", file=sys.stderr)
        return 2
    except json.JSONDecodeError as e:
        print(f"cassl curriculum: {args.indices} is not valid JSON: {e.msg} at line {e.lineno}", file=sys.stderr)
        return 2
    except ValueError as e:
        print(f"cassl curriculum: {args.indices}: {e}", file=sys.stderr)
        return 2
    print(curriculum.describe())
    return 0


def chosen_indices(data, source: str | None) -> dict:
    """The indices in either file format: `cassl analyze --out`'s (S1, ST, S2 at the top) or a run's
    indices.json (one entry per source, `source` naming the one it ranked by). ValueError if absent."""
    if not isinstance(data, dict) or ("S1" in data and source is None):
        return data
    name = source or data.get("source")
    if not isinstance(data.get(name), dict):
        raise ValueError(f"no {name or 'trials or surrogate'} indices in the file")
    return data[name]


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry point."""
    parser = argparse.ArgumentParser(prog="cassl curriculum", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
