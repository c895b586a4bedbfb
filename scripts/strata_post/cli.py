"""Command line: `python -m strata_post COMMAND ...` writes PNG figures of strata output.

    render RUN_DIR --out FILE.png [--field NAME] [--step N] [--view xz|yz|xy] [--edges]
    traction RUN_DIR --out FILE.png
    sections RUN_DIR --out FILE.png
    study STUDY_DIR --out FILE.png [--x PARAM] [--y METRIC ...]
    study STUDY_DIR --out FILE.png --families FAMILY ... --y METRIC ...

Exit status 0 on success, 2 when the input is missing or invalid (the message names the file,
the field or the column, and what is available).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .fields import FieldError
from .run_dir import RunDirError


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m strata_post", description="Figures of strata output, as PNG (headless).")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("render", help="a step of a run as a side view, coloured by a field")
    r.add_argument("run_dir", type=Path, help="output folder of `strata run` (holds result.pvd)")
    r.add_argument("--out", type=Path, required=True, help="PNG file to write")
    r.add_argument("--field", default="pressure", help="point or cell field of the VTU (default pressure); "
                   "vectors are shown as their magnitude")
    r.add_argument("--step", type=int, help="step number N of steps/step_NNNNN.vtu (default: the last written)")
    r.add_argument("--view", default="xz", choices=["xz", "yz", "xy"], help="3D only: projection plane (default xz)")
    r.add_argument("--edges", action="store_true", help="draw the cell edges")

    t = sub.add_parser("traction", help="contact traction of every layer on its substrate against the distance to the nozzle (layers/)")
    t.add_argument("run_dir", type=Path)
    t.add_argument("--out", type=Path, required=True)

    c = sub.add_parser("sections", help="printed cross-sections after 1, 2, 3, ... layers, overlaid")
    c.add_argument("run_dir", type=Path)
    c.add_argument("--out", type=Path, required=True)

    s = sub.add_parser("study", help="result columns of a study's study.csv against a parameter")
    s.add_argument("study", type=Path, help="study folder (holds study.csv) or the study.csv itself")
    s.add_argument("--out", type=Path, required=True)
    s.add_argument("--x", help="column on the horizontal axis (default: the first numeric override)")
    s.add_argument("--y", nargs="+", help="columns to plot (default: every numeric metric column)")
    s.add_argument("--families", nargs="+", help="design charts instead: one column of panels per family column "
                   "(the family's parameter, NaN outside it), one row per --y")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "render":
            from .render import render

            done = render(args.run_dir, args.out, field=args.field, step=args.step, view=args.view, edges=args.edges)
            print(f"{args.out}: {done.field} at step {done.step} (t = {done.time:.6g} s)")
        elif args.command == "traction":
            from .traction import plot_traction

            plot_traction(args.run_dir, args.out)
            print(f"{args.out}: traction against the distance to the nozzle")
        elif args.command == "sections":
            from .sections import plot_sections

            n = plot_sections(args.run_dir, args.out)
            print(f"{args.out}: the cross-sections after {n} instants")
        else:
            from .study import plot_families, plot_study

            if args.families:
                n = plot_families(args.study, args.out, args.families, args.y or [])
                print(f"{args.out}: {len(args.families)} families, {n} runs")
            else:
                cols = plot_study(args.study, args.out, x=args.x, y=args.y)
                print(f"{args.out}: {', '.join(cols)}")
    except (FieldError, RunDirError, ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0
