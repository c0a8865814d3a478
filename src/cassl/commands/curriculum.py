"""Rank the controls into a curriculum by the paper's Eqn. 2 from sensitivity indices in a JSON file
(S1, ST and S2 keyed by control name, as `cassl analyze --out` writes), printing every step with its E
value; `--order a,b,...` checks and prints a fixed order instead. Exit code 2 for unreadable input."""

from cassl_learner.curriculum_cli import add_arguments, run

__all__ = ["add_arguments", "run"]
