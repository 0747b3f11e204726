"""gco: teach an industrial robot to install ceiling tiles from a few demonstrations
(generalized cylinders with orientation).

The workflow, in order:
  gco check-scene --scene S.toml     check the worksite's cells (reach, manipulability, obstacles)
  gco generate-demos / gco record    demonstrations (the scripted expert, or a person)
  gco plan --cell R,C --out P.json   learn, plan the cell's cycle, validate, preview and approve
  gco preview P.json                 the plan rendered again
  gco review P.json                  the plan in a browser, to approve or reject
  gco execute P.json                 the approved plan in PyBullet
  gco export P.json --format F       the approved plan for a controller (KRL, ROS 2, CSV)
  gco demo                           all of it once on the bundled defaults
  gco room ROOM.toml --out DIR       a whole room: stations, order, every cell, executed
  gco experiment NAME                the paper's tables and ours

Exit codes, for every command: 0 success; 1 a failed outcome or check (the job ran); 2 bad
input or a refusal (nothing was done; the message names the next step that works)."""

from __future__ import annotations

import argparse
import sys

from .cliargs import (MAX_JOBS, MAX_PER_CELL, MAX_ROUNDS, MAX_STARTS, Parser, bounded_float, bounded_int,
                      output_dir, output_file, path_arg, run, seed)


def _cell(text: str) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected ROW,COL (e.g. 3,5), got {text!r}") from None
    return r, c


def _generate_demos(args) -> int:
    from .expert import DemonstrationFailed, generate_demos
    from .worksite import load_worksite

    output_dir(args.out, "--out")
    output_file(args.strip, "--strip")
    ws = load_worksite(args.scene)
    cells = args.cells if args.cells else None
    _warn_failing(ws, cells or ws.demonstration_cells, "demonstration")
    verified: list = []
    try:
        demos, cells, names = generate_demos(ws, args.seed, cells=cells, per_cell=args.per_cell,
                                             out_dir=args.out, human=args.human, verified=verified)
    except DemonstrationFailed as exc:
        print(f"gco generate-demos: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {len(demos)} demonstrations ({len(set(cells))} cells) to {args.out}")
    if args.strip:
        _strip(ws, verified[0], cells[0], args.strip)
    return 0


def _warn_failing(ws, cells, role: str) -> None:
    """A warning on stderr for each cell the scene check (gco check-scene) fails."""
    from .scenecheck import SceneChecker

    checker = SceneChecker(ws)
    for cell in cells:
        c = checker.check(tuple(cell), role)
        if not c.ok:
            print(f"warning: {c} (gco check-scene)", file=sys.stderr)


def _strip(ws, joints, cell, path) -> None:
    """Executes a demonstration's verified joint path again and writes the Fig. 24-style strip.
    The verified motion, not the recording: IK on the recorded poses, the tracker's noise in
    them, is another motion, which may collide."""
    from .sim import render_execution

    out = render_execution(ws, joints, cell, path, frames=6, robot=ws.robot())
    print(f"strip of the first demonstration ({out.status}) written to {path}")


def _check_scene(args) -> int:
    from .scenecheck import check_scene
    from .worksite import load_worksite

    if args.scene and args.scene_option:
        raise ValueError("give the scene once (--scene)")
    ws = load_worksite(args.scene or args.scene_option)
    if args.all_cells:
        return _reach_map(ws, args.min_manipulability)
    checks = check_scene(ws, args.min_manipulability)
    if not checks:
        raise ValueError(f"{ws.path}: the scene lists no [cells] to check")
    for c in checks:
        print(c)
    bad = [c for c in checks if not c.ok]
    print(f"{len(checks) - len(bad)} of {len(checks)} cells pass"
          + (f"; failing: {', '.join(str(c.cell) for c in bad)}" if bad else ""))
    return 1 if bad else 0


def _reach_map(ws, min_manipulability: float) -> int:
    """Every cell of the grid checked as a target: a map (row 0 at the bottom, col 0 at the
    left, as seen from below with x to the right) and the reasons of those that fail. Exit 1
    when a cell the scene lists fails."""
    from .scenecheck import check_scene

    cells = [(r, c) for r in range(ws.rows) for c in range(ws.cols)]
    checks = {c.cell: c for c in check_scene(ws, min_manipulability, cells=cells)}
    listed = set(ws.demonstration_cells) | set(ws.target_cells)
    print(f"reach map of {ws.path.name}: o reachable, x not; D, T: the scene's demonstration "
          "and target cells (lower case when they fail)")
    print("      " + "".join(f"{c % 10}" for c in range(ws.cols)))
    for r in reversed(range(ws.rows)):
        row = ""
        for c in range(ws.cols):
            ok = checks[(r, c)].ok
            mark = "D" if (r, c) in ws.demonstration_cells else "T" if (r, c) in ws.target_cells \
                else "o"
            row += (mark if ok else mark.lower() if mark != "o" else "x")
        print(f"  {r:3d} {row}")
    bad = [c for c in checks.values() if not c.ok]
    for c in bad:
        print(f"  {c}")
    print(f"{len(cells) - len(bad)} of {len(cells)} cells reachable")
    return 1 if any(c.cell in listed for c in bad) else 0


def _import_demos(args) -> int:
    from .recorders import import_demos
    from .worksite import load_worksite

    output_dir(args.out, "--out")
    ws = load_worksite(args.scene)
    ws.cell_center(*args.cell)
    done = import_demos(args.sources, args.cell, args.out, topic=args.topic, frame=args.frame,
                        marker=args.marker, body=args.body, calibration=args.calibration,
                        tool_frame=args.tool_frame, split_gap=args.split_gap,
                        dropout=args.dropout)
    from .demos import load_csv

    for path, r in zip(done.paths, done.report):
        load_csv(path, urdf=ws.urdf)  # what was written reads back (the frame converts)
        print(f"{r['name']}: {r['samples']} samples, {r['duration_s']:.2f} s"
              + (f" ({'; '.join(r['notes'])})" if r["notes"] else ""))
    print(f"wrote {len(done.paths)} demonstrations of cell {tuple(args.cell)} to {args.out}")
    return 0


def _record(args) -> int:
    from .teleop import run
    from .worksite import load_worksite

    output_file(args.out, "--out")
    ws = load_worksite(args.scene)
    ws.cell_center(*args.cell)  # validates the cell
    if args.start is not None:
        start = args.start
    else:
        start = None
    return run(ws, args.cell, args.out, rate=args.rate, start_pose=start)


def _experiment(args) -> int:
    from .experiments import run_experiment

    output_file(args.out, "--out")
    if args.address and args.executor != "ray":
        raise ValueError("--address needs --executor ray")
    if args.name == "hitl":
        from .experiments import run_hitl

        if args.methods:
            raise ValueError("--methods does not apply to hitl (it runs GCOT with and without "
                             "refinement)")
        output_dir(args.generated_dir, "--generated-dir")
        run_hitl(starts=args.starts, seed=args.seed, jobs=args.jobs, bundle_dir=args.demos,
                 out=args.out, scenes=args.scenes, quiet=args.quiet, max_rounds=args.max_rounds,
                 clearance=args.clearance, expert_clearance=args.expert_clearance,
                 shift_ratio=args.shift_ratio, follow_guide=args.follow_guide,
                 search_shift_ratio=args.shift_ratio_search, generated=args.generated,
                 generated_dir=args.generated_dir, executor=args.executor, address=args.address)
        return 0
    if args.name == "robustness":
        from .experiments.robustness import run_robustness

        if args.methods:
            raise ValueError("--methods does not apply to robustness (GCO-near and GCOT)")
        run_robustness(starts=args.starts, seed=args.seed, jobs=args.jobs, scene_path=args.scene,
                       bundle_dir=args.demos, out=args.out, quiet=args.quiet)
        return 0
    if args.name == "asbuilt":
        from .experiments.asbuilt import run_asbuilt

        if args.methods:
            raise ValueError("--methods does not apply to asbuilt (GCOT blind and with sensing)")
        run_asbuilt(starts=args.starts, seed=args.seed, jobs=args.jobs, scene_path=args.scene,
                    bundle_dir=args.demos, out=args.out, quiet=args.quiet,
                    executor=args.executor, address=args.address)
        return 0
    _print_preprocess(args.demos)
    run_experiment(args.name, starts=args.starts, seed=args.seed, jobs=args.jobs,
                   scene_path=args.scene, bundle_dir=args.demos, out=args.out,
                   methods=args.methods, quiet=args.quiet, executor=args.executor,
                   address=args.address)
    return 0


def _print_preprocess(bundle) -> None:
    """What preprocessing dropped and warned about, for the demonstrations a command learns."""
    from .demos import default_bundle
    from .skill import learn_bundle, preprocess_notes

    for line in preprocess_notes(learn_bundle(bundle or default_bundle())):
        print(f"preprocess: {line}", file=sys.stderr)


def _demo(args) -> int:
    from .demo import run_demo

    output_dir(args.out, "--out")
    return run_demo(out=args.out, scene_path=args.scene, bundle_dir=args.demos, seed=args.seed,
                    cell=args.cell)


def _pose7(text: str):
    import numpy as np

    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected x,y,z[,qx,qy,qz,qw], got {text!r}") from None
    if len(vals) == 3:
        vals += [0.0, 0.0, 0.0, 1.0]
    if len(vals) != 7 or not all(np.isfinite(vals)):
        raise argparse.ArgumentTypeError(f"expected 3 or 7 finite numbers, got {text!r}")
    q = np.asarray(vals[3:])
    if abs(np.linalg.norm(q) - 1.0) > 1e-3:
        raise argparse.ArgumentTypeError(f"the quaternion in {text!r} is not unit length")
    return np.asarray(vals)


def _joints(text: str):
    import numpy as np

    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected joint values A1,...,A6 in rad, got {text!r}") from None
    if not all(np.isfinite(vals)):
        raise argparse.ArgumentTypeError(f"expected finite joint values, got {text!r}")
    return np.asarray(vals)


def _room(args) -> int:
    from .room import DEFAULT_ROOM, load_room
    from .roomrun import run_room

    from .stations import require_stand

    rooms = list(args.rooms) or [DEFAULT_ROOM]
    loaded = [load_room(r) for r in rooms]  # every room file is checked before any is planned
    for room in loaded:
        require_stand(room)
    names = [r.name for r in loaded]
    if len(set(names)) != len(names):
        raise ValueError(f"two rooms are named {next(n for n in names if names.count(n) > 1)!r}: "
                         "each room writes DIR/<room.name>")
    output_dir(args.out, "--out")
    ok = True
    for path, room in zip(rooms, loaded):
        out = args.out if len(rooms) == 1 else f"{args.out}/{room.name}"
        rec = run_room(path, out, bundle_dir=args.demos, seed=args.seed, jobs=args.jobs,
                       executor=args.executor, address=args.address, quiet=args.quiet)
        s = rec["summary"]
        print(f"room {room.name}: {s['installed']}/{s['installable']} installable cells "
              f"installed ({s['success_rate']:g} %), {s['cells'] - s['installable']} skipped; "
              f"{s['stations']} stations (optimum {'proven' if s['stations_optimal'] else 'not proven'},"
              f" bound {s['stations_lower_bound']}, {s['candidates']} candidates); "
              f"{s['tiles_per_hour']:g} tiles/h ({s['cycles_s']:g} s of cycles, "
              f"{s['platform_moves_s']:g} s of platform moves at {s['platform_speed']:g} m/s); "
              f"planned in {s['plan_s']:g} s, executed in {s['execute_s']:g} s")
        for e in rec["cells"]:
            if e["status"] == "failed":
                print(f"  cell {tuple(e['cell'])}: not installed: {e['reason']}")
        print(f"wrote {out}/room.json, {out}/room.png, {out}/plans/")
        ok = ok and s["installed"] == s["installable"]
    return 0 if ok else 1


def _plan_path(text: str) -> str:
    if not text.lower().endswith((".json", ".npz")):
        raise argparse.ArgumentTypeError(f"plan files end in .json or .npz, got {text!r}")
    return text


def _demonstrator(args):
    from .demonstrators import ExpertDemonstrator, FileDemonstrator, KeyboardDemonstrator

    kind = args.demonstrator
    if kind == "expert":
        return ExpertDemonstrator(seed=args.seed)
    if kind == "file":
        if not args.corrections:
            raise ValueError("--demonstrator file needs --corrections FILE [FILE ...]")
        return FileDemonstrator(args.corrections)
    return KeyboardDemonstrator(out_dir=args.corrections_dir)


def _plan(args) -> int:
    import numpy as np

    from . import _core
    from .approval import ask_terminal, preview
    from .demos import default_bundle, load_demonstrations
    from .planfile import plan_record, save_plan
    from .refine import describe_collision, refine
    from .skill import planner_options
    from .starts import clear_starts, robot_contact
    from .worksite import load_worksite

    output_file(args.out, "--out")
    if args.approve == "ask":
        output_dir(args.preview_dir, "--preview-dir")
    if args.refine and args.demonstrator == "keyboard":
        output_dir(args.corrections_dir, "--corrections-dir")
    ws = load_worksite(args.scene)
    cell = tuple(args.cell)
    ws.cell_center(*cell)
    _warn_failing(ws, [cell], "target")
    bundle = args.demos or default_bundle()
    raw = load_demonstrations(bundle, urdf=ws.urdf)  # another frame: converted with the scene's robot
    choice = None
    if args.skill_cell:
        skill_cell = tuple(args.skill_cell)
    else:
        choice = ws.skill_choice(*cell, cells=sorted(raw))
        skill_cell = choice.cell
    if skill_cell not in raw:
        raise ValueError(f"no demonstrations for cell {skill_cell} in the bundle "
                         f"(cells: {sorted(raw)})")
    robot = ws.robot()
    planner = _core.Planner(robot, ws.fcl_scene(robot, clearance=args.clearance))
    if args.start is None:
        start = clear_starts(ws, cell, 1, args.seed, planner=planner)[0]
    else:
        start = args.start
        contact = robot_contact(planner, ws, start, args.seed)
        if contact is not None:
            raise ValueError(f"--start is physically impossible: holding the tile there puts "
                             f"{contact.body} inside {contact.obstacle}")
    options = planner_options(args.method, ws, args.seed)
    demonstrator = _demonstrator(args) if args.refine else None
    if demonstrator is not None and hasattr(demonstrator, "clearance"):
        demonstrator.clearance = args.clearance

    def decide(plan) -> bool:
        if args.approve == "yes":
            return True
        if args.approve == "no":
            return False
        info = preview(plan, ws, args.preview_dir, cell=cell, robot=robot)
        print(f"preview: {', '.join(info['files'].values())} (simulated: {info['simulated']})")
        return ask_terminal()

    ask_in_loop = args.refine and args.approve == "ask"
    try:
        res = refine(planner, ws, raw[skill_cell], cell, start, demonstrator,
                     max_rounds=args.max_rounds if args.refine else 0, options=options,
                     skill_cell=skill_cell, shift_ratio=args.shift_ratio,
                     follow_guide=args.follow_guide, seed=args.seed,
                     search_shift_ratio=args.shift_ratio_search,
                     approve=decide if ask_in_loop else None)
    finally:
        if demonstrator is not None and hasattr(demonstrator, "close"):
            demonstrator.close()
    plan = res.plan
    t = plan.times
    chosen = choice if choice is not None else f"skill of cell {skill_cell} (--skill-cell)"
    print(f"plan {args.method} for cell {cell}, {chosen}, from "
          f"{np.round(start[:3], 3).tolist()}: {plan.status.name}, {len(plan.poses)} waypoints, "
          f"start {plan.start_case.name}, insertion at {plan.insertion}, "
          f"{len(plan.critical_indices)} critical orientations, plan {t.plan_ms:.1f} ms, "
          f"validation {t.validation_ms:.1f} ms")
    for r in res.rounds:
        line = f"  round {r.round}: {r.plan_status}"
        if r.collision:
            line += f", {r.collision}"
        if r.demonstrated:
            line += f" -> demonstrated ({r.demonstrated})"
        print(line)
    if plan.status == _core.PlanStatus.Collision:
        print(f"validation: {describe_collision(plan)}")
    if plan.status == _core.PlanStatus.IkFailed:
        print(f"IK failed at waypoint {plan.first_ik_failure}")
    approved = None
    if plan.status == _core.PlanStatus.Ok:
        approved = True if ask_in_loop else decide(plan)
    cycle = None
    if plan.status == _core.PlanStatus.Ok and args.cycle and ws.feed is not None:
        from .cycle import CycleFailed, plan_cycle

        try:
            cycle = plan_cycle(ws, robot, np.asarray(plan.joints), cell, seed=args.seed)
        except CycleFailed as exc:
            raise RuntimeError(f"no cycle around the plan: {exc}") from None
        tin, tout = cycle.transfers["transfer_in"], cycle.transfers["transfer_out"]
        print(f"cycle: transfers in {tin.planning_ms + tin.simplify_ms:.0f} ms and out "
              f"{tout.planning_ms + tout.simplify_ms:.0f} ms (OMPL RRT-Connect, simplified), "
              "both clear in the continuous sweep")
    rec = plan_record(plan, ws, cell, start, robot=robot, demonstrations=raw,
                      demonstrations_path=bundle, cycle=cycle,
                      extra=dict(approved=bool(approved), skill_cell=list(skill_cell),
                                 refinement=res.as_dict(),
                                 **({} if choice is None else {"skill_choice": choice.as_dict()})))
    save_plan(args.out, rec)
    from .review import record_page

    page = record_page(args.out, rec, ws)  # the record of what was approved, beside the plan
    if rec.cycle is not None:
        print(f"cycle: {rec.cycle['cycle_s']:.1f} s (" + ", ".join(
            f"{k} {v:.2f}" for k, v in rec.cycle["durations"].items()
            if not k.startswith("stop_")) + ")")
    print(f"wrote {args.out} (approved: {'yes' if approved else 'no'})"
          + (f" and its review page {page}" if page else ""))
    return 0 if (plan.status == _core.PlanStatus.Ok and approved) else 1


def _preview(args) -> int:
    from .approval import preview
    from .planfile import load_plan
    from .worksite import load_worksite

    output_dir(args.out, "--out")
    rec = load_plan(args.plan)
    ws = load_worksite(args.scene or rec.scene)
    if not args.speed > 0:
        raise ValueError(f"--speed must be > 0, got {args.speed}")
    info = preview(rec, ws, args.out, gui=args.gui, speed=args.speed)
    print(f"preview of {args.plan}: {', '.join(f'{k}: {v}' for k, v in info['files'].items())}; "
          f"simulated outcome: {info['simulated']}")
    return 0


def _review(args) -> int:
    from pathlib import Path

    from .review import serve

    if not str(args.plan).lower().endswith((".json", ".npz")) and not Path(args.plan).is_dir():
        raise ValueError(f"plan files end in .json or .npz, got {args.plan!r}")
    return serve(args.plan, args.scene, args.host, args.port, open_browser=not args.no_open)


def _execute(args) -> int:
    from .planfile import checked_plan
    from .sim import World

    rec, ws, robot, _ = checked_plan(args.plan, args.scene, force=args.force)
    from .cycle import execution_events

    tr = rec.trajectory  # the exported trajectory, played as it is exported: a whole cycle too
    with World(ws, gui=args.gui) as world:
        out = world.execute(rec.joints if tr is None else tr.positions, rec.cell, robot=robot,
                            times=None if tr is None else tr.time,
                            **({} if tr is None else execution_events(ws, tr)))
    print(f"outcome: {out.status}, volumetric difference {out.volumetric_difference * 1e6:.2f} "
          f"cm^3 (threshold {out.threshold * 1e6:.1f} cm^3), {out.duration:.2f} s"
          + (f", {out.message}" if out.message else ""))
    return 0 if out.success else 1


def _export(args) -> int:
    from .export import export

    written = export(args.plan, args.format, args.out, force=args.force, scene=args.scene,
                     replace=args.replace, speed_scale=args.speed_scale,
                     from_joints=args.from_joints,
                     **({"krl_motion": args.krl_motion} if args.krl_motion else {}))
    print(written.summary)
    return 0


def _refinement_arguments(p: argparse.ArgumentParser, scope: str = "") -> None:
    """The refinement options `plan` and `experiment hitl` share."""
    from .refine import DEFAULT_SHIFT_RATIO
    from .worksite import DEFAULT_CLEARANCE

    p.add_argument("--max-rounds", type=bounded_int(0, MAX_ROUNDS), default=3, help=f"{scope}corrective "
                   "demonstrations at most (default 3)")
    p.add_argument("--shift-ratio", type=bounded_float(0, 1), default=DEFAULT_SHIFT_RATIO,
                   help=f"{scope}rho of Eq. 10 in [0, 1] (default {DEFAULT_SHIFT_RATIO})")
    p.add_argument("--follow-guide", action=argparse.BooleanOptionalAction, default=True,
                   help=f"{scope}keep the whole plan rho of the way toward the corrective "
                   "demonstration, positions and critical orientations (our extension of Eq. 10, "
                   "the default); --no-follow-guide shifts the first waypoint only, as the paper")
    p.add_argument("--shift-ratio-search", action=argparse.BooleanOptionalAction, default=None,
                   help=f"{scope}after --shift-ratio, try rho = 1.0, 0.8, 0.7, 0.6 and keep the "
                   "first plan that validates (default: with --follow-guide; the paper's reading, "
                   "--no-follow-guide, keeps rho fixed)")
    p.add_argument("--clearance", type=bounded_float(0, 1), default=DEFAULT_CLEARANCE,
                   help=f"{scope}validation margin (m) kept from building-services obstacles "
                   f"(not the grid; default {DEFAULT_CLEARANCE})")


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("gco")
    except PackageNotFoundError:
        from . import _core

        return str(_core.__version__)


def main(argv: list[str] | None = None) -> int:
    parser = Parser(prog="gco", description=__doc__,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"gco {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser,
                                metavar="COMMAND")
    add = sub.add_parser

    def add_parser(name, help, **kw):  # the help line is also the subcommand's description
        return add(name, help=help, description=help[0].upper() + help[1:] + ".", **kw)
    sub.add_parser = add_parser
    d = sub.add_parser("demo", help="the main job: learn from the bundled demos, plan for a new "
                       "start and cell (GCOT), validate, execute in PyBullet, write figures")
    d.add_argument("--out", default="out", help="directory for the figures (default out/)")
    d.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml)")
    d.add_argument("--demos", type=path_arg, default=None, help="demonstration bundle (default data/demos)")
    d.add_argument("--cell", type=_cell, default=None, help="target cell ROW,COL (default: the "
                   "scene's first target cell)")
    d.add_argument("--seed", type=seed, default=0, help="seed of the start sampler (default 0)")
    d.set_defaults(func=_demo)

    rm = sub.add_parser("room", help="install whole rooms: stations (the fewest, an exact set "
                        "cover), an order, each cell's cycle validated against the tiles before "
                        "it, the room executed in one PyBullet world, every cell not installed "
                        "named; writes DIR/room.json, DIR/room.png and a plan file per cell")
    rm.add_argument("rooms", nargs="*", type=path_arg, metavar="ROOM", help="room TOML files "
                    "(default assets/rooms/office.toml); several: a floor, one job, each room "
                    "in DIR/<its name>")
    rm.add_argument("--out", required=True, help="output directory")
    rm.add_argument("--demos", type=path_arg, default=None, help="demonstration bundle "
                    "(default data/demos)")
    rm.add_argument("--jobs", type=bounded_int(1, MAX_JOBS), default=1,
                    help=f"parallel processes for the cells' plans, or CPUs of a local Ray "
                    f"instance, at most {MAX_JOBS} (default 1)")
    rm.add_argument("--executor", choices=("local", "ray"), default="local",
                    help="where the cells are planned: local processes (default) or Ray tasks")
    rm.add_argument("--address", default=None, help="--executor ray: address of a Ray cluster")
    rm.add_argument("--seed", type=seed, default=0, help="seed of the starts and transfers "
                    "(default 0)")
    rm.add_argument("--quiet", action="store_true", help="no progress bars")
    rm.set_defaults(func=_room)

    e = sub.add_parser("experiment", help="reproduce the paper's Tables 1-3 (phase1, table2, "
                       "phase2)")
    e.add_argument("name", choices=("phase1", "table2", "phase2", "hitl", "robustness", "asbuilt"),
                   help="phase1, table2, phase2 (the paper's tables), hitl (obstacle scenes, "
                   "refinement), robustness (spoilt demonstrations, robust steps on and off; "
                   "--demos: the set to spoil, default data/demos_ideal) or asbuilt (GCOT on "
                   "as-built grids of the scene's [tolerance] at 0, 2, 5, 10 mm, blind and "
                   "with the target cell measured; --starts per target cell, default 3)")
    e.add_argument("--jobs", type=bounded_int(1, MAX_JOBS), default=1,
                   help=f"parallel processes, or CPUs of a local Ray instance, at most {MAX_JOBS} "
                   "(default 1)")
    e.add_argument("--executor", choices=("local", "ray"), default="local",
                   help="where the cases run: local processes (default) or Ray tasks "
                   "(pip install 'gco[cluster]')")
    e.add_argument("--address", default=None, help="--executor ray: address of an existing "
                   "Ray cluster (default: start a local instance)")
    e.add_argument("--out", default=None, help="write the results as JSON to this path")
    e.add_argument("--seed", type=seed, default=0, help="seed of the start samplers (default 0)")
    e.add_argument("--starts", type=bounded_int(1, MAX_STARTS), default=None,
                   help="starts per cylinder (phase1/table2, default 50) or per target cell "
                   f"(phase2, default 10), at most {MAX_STARTS}")
    e.add_argument("--methods", nargs="+", default=None, help="methods to run, e.g. GC GCO-1 "
                   "GCO-204 GCO-near GCO-every GCT GCOT")
    e.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml)")
    e.add_argument("--demos", type=path_arg, default=None, help="demonstration bundle (default data/demos)")
    e.add_argument("--quiet", action="store_true", help="no progress bar or table")
    e.add_argument("--scenes", nargs="+", default=None, help="hitl: obstacle scene files "
                   "(default: duct_over_cell, sprinkler_pipe and cable_tray in assets/scenes, "
                   "unless --generated is given)")
    e.add_argument("--generated", type=bounded_int(0, MAX_STARTS), default=0, metavar="N",
                   help="hitl: also N obstacle scenes generated from --seed (gco.obstacles: a "
                   "duct drop, pipe, tray or sprinkler head across a random target cell's "
                   "approach), one case each")
    e.add_argument("--generated-dir", type=path_arg, default=None, help="hitl: write the "
                   "generated scenes there (default: a temporary directory, removed after)")
    _refinement_arguments(e, "hitl: ")
    e.add_argument("--expert-clearance", type=bounded_float(0, 1), default=e.get_default("clearance"),
                   help="hitl: margin (m) the expert demonstrator keeps from them (default "
                   f"{e.get_default('clearance')})")
    e.set_defaults(func=_experiment)

    g = sub.add_parser("generate-demos", help="scripted expert demonstrations, verified in FCL "
                       "and PyBullet (the bundled set: 3 cells x 4)")
    g.add_argument("--seed", type=seed, default=0, help="seed of the expert's random stream "
                   "(default 0; the bundled set: 2026)")
    g.add_argument("--out", required=True, help="output directory (CSV per demo + demos.npz)")
    g.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml)")
    g.add_argument("--cells", type=_cell, nargs="*", help="ROW,COL cells (default: the "
                   "scene's [cells] demonstration list)")
    g.add_argument("--per-cell", type=bounded_int(1, MAX_PER_CELL), default=4,
                   help=f"demonstrations per cell, at most {MAX_PER_CELL} (default 4)")
    g.add_argument("--human", choices=("ideal", "typical", "poor"), default="typical",
                   help="how imperfect the demonstrator is (gco.human; default typical)")
    g.add_argument("--strip", default=None, help="also render the first demonstration's "
                   "execution as a PNG strip (Fig. 24) to this path")
    g.set_defaults(func=_generate_demos)

    from .scenecheck import MIN_MANIPULABILITY

    cs = sub.add_parser("check-scene", help="check every [cells] entry of a scene: IK and "
                        "manipulability at the seat, no link in the grid along the expert's "
                        "typical demonstration, no obstacle at the seat or below it; exit 0 "
                        "when all pass, 1 when some fail, 2 on bad input")
    cs.add_argument("--scene", dest="scene_option", metavar="SCENE", default=None, help="worksite TOML "
                    "(default ceiling_t24.toml)")
    cs.add_argument("scene", nargs="?", default=None, help=argparse.SUPPRESS)  # the old spelling
    cs.add_argument("--all-cells", action="store_true", help="check every cell of the grid as "
                    "a target and print the reach map (exit 1 when a cell the scene lists fails)")
    cs.add_argument("--min-manipulability", type=bounded_float(0, 1), default=MIN_MANIPULABILITY,
                    help="floor of the seat's manipulability (Yoshikawa's, linear rows over the "
                    f"arm's reach; default {MIN_MANIPULABILITY})")
    cs.set_defaults(func=_check_scene)

    im = sub.add_parser("import-demos", help="demonstrations from recorders: ROS 2 bags (a "
                        "PoseStamped topic or a /tf frame; sqlite3 or mcap) and OptiTrack Motive "
                        "CSV exports, written as a bundle directory")
    im.add_argument("sources", nargs="+", type=path_arg, help="bag directories or files, Motive CSVs")
    im.add_argument("--cell", type=_cell, required=True, help="the target cell ROW,COL they demonstrate")
    im.add_argument("--out", required=True, help="bundle directory to write")
    im.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml): "
                    "its grid checks the cell, its URDF the tool frame")
    im.add_argument("--topic", default=None, help="bags: a geometry_msgs/PoseStamped topic")
    im.add_argument("--frame", default=None, help="bags: a frame of /tf (chained through "
                    "/tf_static to its tree's root)")
    im.add_argument("--marker", default=None, help="bags: a topic whose every message starts a "
                    "new demonstration")
    im.add_argument("--body", default=None, help="Motive CSV: the rigid body's name")
    im.add_argument("--calibration", default=None, help="YAML of the tracker's frame in the "
                    "world: translation: [x, y, z] (m), rotation: [qx, qy, qz, qw]")
    im.add_argument("--tool-frame", default="tcp", help="the URDF link the tracked body is "
                    "fixed to (default tcp; tool0, flange: converted on load)")
    im.add_argument("--split-gap", type=bounded_float(0.001, 3600), default=1.0,
                    help="a gap in time (s) that ends a demonstration (default 1)")
    im.add_argument("--dropout", type=bounded_float(0.001, 3600), default=0.1,
                    help="shorter gaps (s) than the split gap that are reported as tracker "
                    "dropouts (default 0.1)")
    im.set_defaults(func=_import_demos)

    from .teleop import KEYS

    r = sub.add_parser("record", help="record a demonstration with the keyboard (PyBullet GUI)",
                       epilog="keys:\n" + KEYS, formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml)")
    r.add_argument("--cell", type=_cell, required=True, help="target cell ROW,COL")
    r.add_argument("--out", required=True, help="CSV file to write")
    r.add_argument("--rate", type=bounded_float(1, 1000), default=50.0, help="recording rate, Hz (default 50)")
    r.add_argument("--start", type=_pose7, default=None, help="start tool pose x,y,z[,qx,qy,qz,qw] "
                   "(default: level, 0.3 m under the cell, on the robot's side)")
    r.set_defaults(func=_record)

    pl = sub.add_parser("plan", help="plan for a start and a target cell (demos + scene), "
                        "with the whole cycle around it when the scene has a [feed], validate, "
                        "optionally refine, approve; write a plan file")
    pl.add_argument("--cell", type=_cell, required=True, help="target cell ROW,COL")
    pl.add_argument("--out", type=_plan_path, required=True, help="plan file (.json or .npz)")
    pl.add_argument("--scene", default=None, help="worksite TOML (default ceiling_t24.toml)")
    pl.add_argument("--demos", type=path_arg, default=None, help="demonstration bundle (default data/demos)")
    pl.add_argument("--start", type=_pose7, default=None, help="start tool pose x,y,z[,qx,qy,qz,"
                    "qw] (default: sampled outside the cylinder from --seed)")
    pl.add_argument("--skill-cell", type=_cell, default=None, help="demonstration cell to adapt "
                    "(default: the one nearest the target in bearing and reach from the robot base)")
    pl.add_argument("--method", default="GCOT", choices=("GC", "GCO", "GCO-1", "GCO-near",
                    "GCO-every", "GCT", "GCOT"), help="method (default GCOT)")
    pl.add_argument("--seed", type=seed, default=0, help="seed of the start sampler, the planner "
                    "and the expert demonstrator (default 0)")
    pl.add_argument("--approve", choices=("ask", "yes", "no"), default="ask", help="ask "
                    "(default): write the preview, then prompt y/n, where anything but y is a "
                    "no; yes: approve (scripts); no: reject")
    pl.add_argument("--preview-dir", default="preview", help="where --approve ask writes the "
                    "preview images (default preview/)")
    pl.add_argument("--cycle", action=argparse.BooleanOptionalAction, default=True,
                    help="plan the whole cycle around the skill when the scene has a [feed]: "
                    "take the tile there, transfer (OMPL), the skill, release, retract, "
                    "transfer back (default); --no-cycle: the skill alone")
    pl.add_argument("--refine", action="store_true", help="on a collision (or a rejection with "
                    "--approve ask) ask for corrective demonstrations")
    pl.add_argument("--demonstrator", choices=("expert", "file", "keyboard"), default="expert",
                    help="who demonstrates the correction (default: the scripted expert)")
    pl.add_argument("--corrections", nargs="+", default=None, help="CSV/NPZ files for "
                    "--demonstrator file, used in order")
    pl.add_argument("--corrections-dir", default="corrections", help="where --demonstrator "
                    "keyboard saves recordings (default corrections/)")
    _refinement_arguments(pl)
    pl.set_defaults(func=_plan)

    pv = sub.add_parser("preview", help="render a plan file: an image strip of the simulated "
                        "execution and the cylinder plot (and the GUI playback with --gui)")
    pv.add_argument("plan", type=_plan_path, help="plan file (.json or .npz)")
    pv.add_argument("--out", default="preview", help="output directory (default preview/)")
    pv.add_argument("--scene", default=None, help="worksite TOML (default: the plan's scene)")
    pv.add_argument("--gui", action="store_true", help="also play it in the PyBullet GUI")
    pv.add_argument("--speed", type=float, default=1.0, help="GUI replay speed, x real time "
                    "(default 1)")
    pv.set_defaults(func=_preview)

    rv = sub.add_parser("review", help="review a plan in a browser: serve a local 3D page "
                        "(scene, robot and tile animated, phases, closest approach) with "
                        "Approve / Reject, written into the plan file")
    rv.add_argument("plan", help="plan file (.json or .npz)")
    rv.add_argument("--scene", default=None, help="worksite TOML (default: the plan's scene)")
    rv.add_argument("--port", type=bounded_int(0, 65535), default=8080,
                    help="port to serve on (default 8080; 0: a free one)")
    rv.add_argument("--host", default="127.0.0.1", help="address to serve on (default "
                    "127.0.0.1; 0.0.0.0 for a tablet on the site's network)")
    rv.add_argument("--no-open", action="store_true", help="do not open a browser")
    rv.set_defaults(func=_review)

    ex = sub.add_parser("execute", help="execute an approved plan file in PyBullet; exit 0 on "
                        "success, 1 on a failed outcome, 2 on bad input or a refusal")
    ex.add_argument("plan", type=_plan_path, help="plan file (.json or .npz)")
    ex.add_argument("--scene", default=None, help="worksite TOML (default: the plan's scene)")
    ex.add_argument("--gui", action="store_true", help="PyBullet GUI (needs a display)")
    ex.add_argument("--force", action="store_true", help="execute a plan that was not approved, "
                    "or whose scene or URDF changed (never one that fails its checks)")
    ex.set_defaults(func=_execute)

    from .export import FORMATS

    xp = sub.add_parser("export", help="write an approved plan's trajectory for a controller: "
                        f"{', '.join(FORMATS)}")
    xp.add_argument("plan", type=_plan_path, help="plan file (.json or .npz)")
    xp.add_argument("--format", required=True, choices=FORMATS, help="what to write")
    xp.add_argument("--out", required=True, help="output file (krl: the .src; its .dat beside it)")
    xp.add_argument("--scene", default=None, help="worksite TOML (default: the plan's scene); "
                    "a scene other than the one it was planned on is refused")
    xp.add_argument("--force", action="store_true", help="export a plan that was not approved, "
                    "or whose scene or URDF changed (never one that fails its checks)")
    xp.add_argument("--speed-scale", type=bounded_float(1e-3, 1.0), default=1.0,
                    help="ros2-*, csv: slow the whole trajectory uniformly (1/S of the time, "
                    "within the limits), e.g. 0.25 for a first run (default 1)")
    xp.add_argument("--from-joints", type=_joints, default=None, help="ros2-*, csv: start with "
                    "a move from this joint state A1,...,A6 (rad) to the plan's first point, "
                    "planned by OMPL and checked like the cycle's transfers")
    xp.add_argument("--replace", action="store_true", help="ros2-bag: replace an existing bag "
                    "directory (one that holds only a rosbag2 bag)")
    xp.add_argument("--krl-motion", choices=("SPTP", "PTP"), default=None, help="krl: SPTP "
                    "spline (KSS 8.3+, default) or PTP ... C_PTP (older controllers)")
    xp.set_defaults(func=_export)

    args, extra = parser.parse_known_args(_negative_cells(argv))
    if extra:  # named by the subcommand they were given to
        print(f"gco {args.command}: unrecognized arguments: {' '.join(extra)} (see gco "
              f"{args.command} --help)", file=sys.stderr)
        return 2
    return run(args.command, lambda: args.func(args))


def _negative_cells(argv):
    """`--cell -1,3` as `--cell=-1,3`: argparse takes an argument that starts with a dash for
    an option, and the cell's own check then names what is wrong with it."""
    argv = list(sys.argv[1:] if argv is None else argv)
    out = []
    for i, a in enumerate(argv):
        if out and out[-1] in ("--cell", "--skill-cell") and a.startswith("-") and a[1:2].isdigit():
            out[-1] = f"{out[-1]}={a}"
            continue
        out.append(a)
    return out


if __name__ == "__main__":
    sys.exit(main())
