"""Engines under the experiment drivers (Algorithm 1, the study: their TrialExecutor): the graph (the default of
`cassl run`, `collect` and `evaluate`: a real robot's way) or in-process workers (local.py)."""
