"""docker/smoke.sh's check: every trial the profile plans is in the run folder's bags exactly once.

    check_bag.py RUN_DIR PROFILE

The bags are read with plain rosbags (the message definitions stored in the bag, no CASSL types), as anyone
replaying them elsewhere would; the plan comes from the profile (cassl.experiment.plan).
"""

import sys
from collections import Counter
from pathlib import Path

from rosbags.highlevel import AnyReader

from cassl.experiment.objects import object_splits
from cassl.experiment.plan import experiment_plan
from cassl.experiment.profile import load_profile


def main(run_dir: Path, profile: str) -> int:
    bags = sorted(p for p in (run_dir / "bags").iterdir() if (p / "metadata.yaml").is_file())
    with AnyReader(bags) as reader:
        trials = [c for c in reader.connections if c.topic == "/cassl/trials"]
        ids = Counter(reader.deserialize(raw, c.msgtype).trial_id for c, _, raw in reader.messages(trials))
    planned = {t.trial_id for t in experiment_plan(load_profile(profile), object_splits)}
    missing, twice, unplanned = planned - set(ids), [i for i, n in ids.items() if n > 1], set(ids) - planned
    print(f"[smoke] {len(bags)} bag(s), {sum(ids.values())} trial records: {len(planned) - len(missing)} of "
          f"{len(planned)} planned trials, {len(missing)} missing, {len(twice)} recorded twice, "
          f"{len(unplanned)} not planned")
    return 0 if not (missing or twice or unplanned) else 1


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]), sys.argv[2]))
