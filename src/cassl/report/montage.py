"""A montage of each replicate's grasps, cut from the study's bags: the crops cassl's final model saw on the
paired evaluation, successes above and failures below, with the patch centre and the controls."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from cassl.experiment.study import session_name
from cassl.report.study_figures import DPI, montage
from cassl.report.study_summary import REFERENCE
from cassl_base.codes import Phase


def write_montages(study_dir: Path, seeds: Sequence[int]) -> None:
    """seed_S/montage.png for each replicate whose records are in study_dir/bags (kept as is when there are
    none, as in a committed copy)."""
    from cassl.bag.trials import load_trials
    from cassl.report.run_folder import closed_bags
    from cassl_base.errors import ConfigError

    try:
        records = load_trials(closed_bags(study_dir / "bags", []))
    except ConfigError:  # no bags (a committed copy), or none closed yet (a study still running)
        return
    for seed in seeds:
        session = session_name(seed, REFERENCE)
        final = max((r.stage for r in records if r.session == session and r.phase == Phase.EVALUATION), default=None)
        chosen = [r for r in records if r.session == session and r.phase == Phase.EVALUATION and r.stage == final]
        figure = montage(chosen, f"{REFERENCE} M{final}, seed {seed}: greedy grasps on the paired evaluation "
                                 "(θ α β in degrees, h height, m mode, f force)")
        if figure is not None:
            figure.savefig(study_dir / f"seed_{seed}" / "montage.png", dpi=DPI)
