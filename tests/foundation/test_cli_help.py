"""Every command's --help gives each option's default (argparse, no graph)."""

import argparse
import importlib

from cassl.cli import COMMANDS, DefaultsFormatter, build_parser


def _options(parser: argparse.ArgumentParser, prefix: str):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                yield from _options(child, f"{prefix} {name}")
        elif action.option_strings and action.default not in (None, argparse.SUPPRESS) and action.default is not False:
            yield prefix, action


def test_every_option_with_a_default_says_it_in_its_help():
    missing = []
    for name, (module, _) in COMMANDS.items():
        parser = argparse.ArgumentParser(formatter_class=DefaultsFormatter)
        importlib.import_module(module).add_arguments(parser)
        missing += [f"{where} {a.option_strings[-1]}" for where, a in _options(parser, name) if not a.help]
    assert not missing, missing
    text = build_parser("train").format_help() + build_parser("train")._subparsers._group_actions[0].choices[
        "train"].format_help()
    assert "--lr LR               Adam learning rate (default: 0.0001)" in text
    assert "(default: 0)" in text  # a default of 0 is a default
