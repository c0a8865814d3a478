"""One in-process worker's side: its robot, built once per process, runs trials and hands back each record
serialized (CDR, as the graph's recorder receives it) with the traceback of an unexpected error."""

from __future__ import annotations

import atexit
import hashlib
import importlib
import os
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path

from rclpy.serialization import serialize_message

from cassl.experiment.plan import PlannedTrial
from cassl.experiment.steps import Sampling
from cassl.orchestrator import records
from cassl.orchestrator.trial import run_grasp_trial

_state: dict = {}  # this process's robot, its name and the checkpoint its policy holds


def _leave() -> None:
    """The worker's exit: flushed, then os._exit (OMPL 1.7 aborts while its objects are destroyed at the
    interpreter's exit, as cassl.run_node's nodes leave too)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def start(target: str, parameters: Mapping[str, dict], name: str = "") -> None:
    """Build this process's robot: `target` "module:Class", called with the graph's node parameters."""
    import torch
    atexit.register(_leave)
    torch.set_num_threads(1)  # one core a worker, as the graph's policy server has (torch_threads 1)
    module, _, attr = target.partition(":")
    robot = getattr(importlib.import_module(module), attr)(parameters)
    _state.update(robot=robot, checkpoint=None, name=name or f"worker_{os.getpid()}")


def run(trial: PlannedTrial, sampling: Sampling, checkpoint: Path | None, session: str) -> tuple[bytes, str]:
    """Run one trial with the policy at `checkpoint` (None: none needed): its GraspTrial serialized, and the
    traceback of an unexpected error ('' when none)."""
    robot = _state["robot"]
    if checkpoint is not None and checkpoint != _state["checkpoint"]:
        robot.load_policy(checkpoint)
        _state["checkpoint"] = checkpoint
    result = run_grasp_trial(robot, trial, sampling)
    msg = records.trial_message(trial, sampling, result, session, _state["name"], robot.clock())
    return serialize_message(msg), result.error


def run_anywhere(target: str, parameters: Mapping[str, dict], trial: PlannedTrial, sampling: Sampling,
                 model: tuple[str, bytes] | None, session: str) -> tuple[bytes, str]:
    """`run` in a process that may not have a robot yet, on a machine that may not have the checkpoint's file (a
    Ray cluster's): the robot built on the first call, the model shipped as its file's name and bytes and
    written once into this process's folder under that name (so its model id is the file's own)."""
    if "robot" not in _state:
        start(target, parameters)
    checkpoint = None
    if model is not None:
        name, data = model
        folder = Path(tempfile.gettempdir()) / f"cassl-worker-{os.getpid()}" / hashlib.sha256(data).hexdigest()[:16]
        checkpoint = folder / name
        if not checkpoint.exists():
            folder.mkdir(parents=True, exist_ok=True)
            checkpoint.write_bytes(data)
    return run(trial, sampling, checkpoint, session)
