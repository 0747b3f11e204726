"""The ``gco`` command."""

from __future__ import annotations

import argparse
import sys


def _cell(text: str) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected ROW,COL (e.g. 3,5), got {text!r}") from None
    return r, c


def _generate_demos(args) -> int:
    from .expert import DemonstrationFailed, generate_demos
    from .worksite import load_worksite

    ws = load_worksite(args.scene)
    cells = args.cells if args.cells else None
    try:
        demos, cells, names = generate_demos(ws, args.seed, cells=cells, per_cell=args.per_cell,
                                             out_dir=args.out)
    except DemonstrationFailed as exc:
        print(f"gco generate-demos: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {len(demos)} demonstrations ({len(set(cells))} cells) to {args.out}")
    if args.strip:
        _strip(ws, demos[0], cells[0], args.strip)
    return 0


def _strip(ws, demo, cell, path) -> None:
    """Executes one demonstration through IK and writes the Fig. 24-style strip."""
    import numpy as np

    from .sim import render_execution, seed_configuration

    robot = ws.robot()
    P = np.column_stack([demo.positions, demo.orientations])
    ik = robot.inverse_kinematics_path(P, seed_configuration(robot, ws, P[0]))
    out = render_execution(ws, np.asarray(ik.q), cell, path, frames=6, robot=robot)
    print(f"strip of the first demonstration ({out.status}) written to {path}")


def _record(args) -> int:
    from .teleop import run
    from .worksite import load_worksite

    ws = load_worksite(args.scene)
    ws.cell_center(*args.cell)  # validates the cell
    return run(ws, args.cell, args.out, rate=args.rate)


def _experiment(args) -> int:
    from .experiments import run_experiment

    if args.jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
    if args.starts is not None and args.starts < 1:
        raise ValueError(f"--starts must be >= 1, got {args.starts}")
    run_experiment(args.name, starts=args.starts, seed=args.seed, jobs=args.jobs,
                   scene_path=args.scene, bundle_dir=args.demos, out=args.out,
                   methods=args.methods, quiet=args.quiet)
    return 0


def _demo(args) -> int:
    from .demo import run_demo

    return run_demo(out=args.out, scene_path=args.scene, bundle_dir=args.demos, seed=args.seed,
                    cell=args.cell)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="gco", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="the main job: learn from the bundled demos, plan for a new "
                       "start and cell (GCOT), validate, execute in PyBullet, write figures")
    d.add_argument("--out", default="out", help="directory for the figures (default out/)")
    d.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml)")
    d.add_argument("--demos", default=None, help="demonstration bundle (default data/demos)")
    d.add_argument("--cell", type=_cell, default=None, help="target cell ROW,COL (default: the "
                   "scene's first target cell)")
    d.add_argument("--seed", type=int, default=0, help="seed of the start sampler (default 0)")
    d.set_defaults(func=_demo)

    e = sub.add_parser("experiment", help="reproduce the paper's Tables 1-3 (phase1, table2, "
                       "phase2)")
    e.add_argument("name", choices=("phase1", "table2", "phase2"))
    e.add_argument("--jobs", type=int, default=1, help="parallel processes (default 1)")
    e.add_argument("--out", default=None, help="write the results as JSON to this path")
    e.add_argument("--seed", type=int, default=0, help="seed of the start samplers (default 0)")
    e.add_argument("--starts", type=int, default=None, help="starts per cylinder (phase1/table2, "
                   "default 50) or per target cell (phase2, default 10)")
    e.add_argument("--methods", nargs="+", default=None, help="methods to run, e.g. GC GCO-1 "
                   "GCO-204 GCO-near GCO-every GCT GCOT")
    e.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml)")
    e.add_argument("--demos", default=None, help="demonstration bundle (default data/demos)")
    e.add_argument("--quiet", action="store_true", help="no progress bar or table")
    e.set_defaults(func=_experiment)

    g = sub.add_parser("generate-demos", help="scripted expert demonstrations, verified in FCL "
                       "and PyBullet (the bundled set: 3 cells x 4)")
    g.add_argument("--seed", type=int, required=True, help="seed of the expert's random stream")
    g.add_argument("--out", required=True, help="output directory (CSV per demo + demos.npz)")
    g.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml)")
    g.add_argument("--cells", type=_cell, nargs="*", help="ROW,COL cells (default: the "
                   "scene's [cells] demonstration list)")
    g.add_argument("--per-cell", type=int, default=4, help="demonstrations per cell (default 4)")
    g.add_argument("--strip", default=None, help="also render the first demonstration's "
                   "execution as a PNG strip (Fig. 24) to this path")
    g.set_defaults(func=_generate_demos)

    r = sub.add_parser("record", help="record a demonstration with the keyboard (PyBullet GUI)")
    r.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml)")
    r.add_argument("--cell", type=_cell, required=True, help="target cell ROW,COL")
    r.add_argument("--out", required=True, help="CSV file to write")
    r.add_argument("--rate", type=float, default=50.0, help="recording rate, Hz (default 50)")
    r.set_defaults(func=_record)

    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"gco {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
