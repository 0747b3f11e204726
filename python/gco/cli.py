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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="gco", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="run the main job on the bundled defaults")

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
    if not hasattr(args, "func"):
        raise SystemExit(f"gco {args.command}: not available yet")
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"gco {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
