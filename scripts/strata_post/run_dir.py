"""A run's output folder: its steps (`result.pvd` → `steps/step_NNNNN.vtu`) and other files."""

from __future__ import annotations

import re
from pathlib import Path

from .series import read_pvd

_STEP = re.compile(r"step_(\d+)\.vtu$")


class RunDirError(ValueError):
    """A run folder, or a file or step in it, that is missing (the message says what is needed)."""


def steps(run_dir: Path) -> list[tuple[int, float, Path]]:
    """`(step number, time in s, vtu path)` of every written step, in the order of `result.pvd`.

    The step number is the `NNNNN` of `steps/step_NNNNN.vtu`, the step counter of `history.csv`.
    """
    pvd = Path(run_dir) / "result.pvd"
    if not pvd.is_file():
        raise RunDirError(f"{pvd}: not found; RUN_DIR must be the output folder of `strata run` "
                          "(it holds result.pvd and steps/)")
    out = []
    for time, vtu in read_pvd(pvd):
        m = _STEP.search(vtu.name)
        if m is None:
            raise RunDirError(f"{pvd}: entry {vtu.name}, expected files named step_NNNNN.vtu")
        out.append((int(m.group(1)), time, vtu))
    if not out:
        raise RunDirError(f"{pvd}: lists no steps")
    return out


def pick_step(run_dir: Path, step: int | None) -> tuple[int, float, Path]:
    """The written step `step` (a step number), or the last one when `step` is None."""
    all_steps = steps(run_dir)
    if step is None:
        return all_steps[-1]
    for s in all_steps:
        if s[0] == step:
            return s
    numbers = [s[0] for s in all_steps]
    shown = ", ".join(map(str, numbers)) if len(numbers) <= 12 else \
        ", ".join(map(str, numbers[:6])) + ", …, " + ", ".join(map(str, numbers[-3:]))
    raise RunDirError(f"{run_dir}: step {step} was not written; written steps: {shown}")


def require_file(run_dir: Path, name: str, what: str) -> Path:
    """`run_dir/name`, or a [`RunDirError`] saying that this figure needs it and what it holds."""
    path = Path(run_dir) / name
    if not path.exists():
        raise RunDirError(f"{path}: not found; {what}")
    return path
