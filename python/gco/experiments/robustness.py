"""``gco experiment robustness``: success against how imperfect the demonstrations are.

The ideal bundle (``data/demos_ideal``) is spoiled the way real recordings are, kind by kind
and level by level (all seeded, figures from :mod:`gco.human`):

- ``jitter`` 0 / 0.5 / 1 / 2 mm: every demo trembles (band-limited, that many mm and half as
  many degrees rms) through the seating, with 2-4 pauses of 0.5-2 s;
- ``tracker`` 0 / 1 / 3 / 5 mm: one demo per cell gets i.i.d. tracker noise (that many mm and
  0.4 deg per mm);
- ``pauses`` 0 / 1: every demo, 2-4 pauses of 0.5-2 s;
- ``outlier4`` and ``outlier5``: one outlier among 4 (it replaces a demo) or among 5 (added):
  ``wrong_cell`` (a demonstration of another cell), ``offset`` (shifted 0.15 m), ``failed``
  (the tile hit the grid at 60 % of the motion and was lowered 0.2 m again).

GCO-near (phase-1 starts on the first section) and GCOT (phase-2 starts, the first three
target cells) run with the robust steps on (smoothing, outlier rejection, goal anchoring: the
defaults) and off (``/raw``: the paper's steps). Writes the success-rate table, JSON with the
other experiments' ``methods`` / ``cases`` shape (methods keyed ``kind level method``) and a
plot of success against level, one line per method and setting.
"""

from __future__ import annotations

import zlib
from pathlib import Path
from typing import Sequence

import numpy as np

from .. import _core, human
from ..atomic import write_json
from ..demos import _demonstration, load_bundle, save_set
from ..scenecheck import SceneChecker, skipped_record, usable_cells
from ..skill import learn, learn_bundle
from .records import Case, Result
from .runner import Progress, Settings, context, run_cases
from .tables import phase1_cases, phase2_cases, plan_and_execute, summarize

SWEEP = {
    "jitter": (0.0, 0.5, 1.0, 2.0),
    "tracker": (0.0, 1.0, 3.0, 5.0),
    "pauses": (0, 1),
    "outlier4": ("wrong_cell", "offset", "failed"),
    "outlier5": ("wrong_cell", "offset", "failed"),
}
METHODS = ("GCO-near", "GCOT")
SETTINGS = ("robust", "raw")
STREAM = 0x726F_6275  # "robu": the perturbations' own seed stream


def _rng(seed: int, *key) -> np.random.Generator:
    ss = np.random.SeedSequence(entropy=[int(seed), *(zlib.crc32(str(k).encode()) for k in key)],
                                spawn_key=(STREAM,))
    return np.random.Generator(np.random.PCG64(ss))


def _arrays(d):
    return np.asarray(d.time, float), np.column_stack([d.positions, d.orientations])


def _outlier(kind: str, cell, bundle, rng) -> tuple[np.ndarray, np.ndarray]:
    own = bundle.for_cell(cell)[0]
    if kind == "wrong_cell":
        other = next(c for c in bundle.target_cells if tuple(c) != tuple(cell))
        return _arrays(bundle.for_cell(other)[1])
    T, P = _arrays(own)
    if kind == "offset":
        P = P.copy()
        P[:, :2] += 0.15 * np.array([np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)])
        return T, P
    if kind == "failed":  # stopped at the grid, then lowered 0.2 m over 2 s
        k = int(0.6 * len(T))
        down = np.repeat(P[k - 1:k], 100, axis=0)
        down[:, 2] -= np.linspace(0.0, 0.2, 101)[1:]
        return (np.concatenate([T[:k], T[k - 1] + 0.02 * np.arange(1, 101)]),
                np.concatenate([P[:k], down]))
    raise ValueError(f"unknown outlier kind '{kind}'")


def perturbed_set(bundle, kind: str, level, seed: int):
    """(demos, cells, names) of the ideal bundle spoiled by one kind at one level."""
    demos, cells, names = [], [], []
    for cell in bundle.target_cells:
        rng = _rng(seed, kind, level, *cell)
        own = [_arrays(d) for d in bundle.for_cell(cell)]
        for i, (T, P) in enumerate(own):
            if kind == "jitter" and level > 0:
                P = P.copy()
                P[:, :3] += human.band_limited(rng, len(P), 50.0, level * 1e-3)
                P = human.rotate_by(P, human.band_limited(rng, len(P), 50.0, np.radians(level / 2)))
            if (kind == "jitter" and level > 0) or (kind == "pauses" and level):
                T, P = human.insert_pauses(T, P, int(rng.integers(2, 5)), (0.5, 2.0), rng)
            if kind == "tracker" and level > 0 and i == 0:
                P = human.tracker_noise(P, level * 1e-3, np.radians(0.4 * level), rng)
            own[i] = (T, P)
        if kind == "outlier4":
            own[0] = _outlier(level, cell, bundle, rng)
        elif kind == "outlier5":
            own.append(_outlier(level, cell, bundle, rng))
        for i, (T, P) in enumerate(own):
            demos.append(_demonstration(T, P[:, :3], P[:, 3:]))
            cells.append(tuple(cell))
            names.append(f"cell_{cell[0]}_{cell[1]}_demo_{i}")
    return demos, cells, names


_RAW = _core.PreprocessOptions()
_RAW.smooth = False
_RAW.reject_outliers = False
_RAW.max_disagreement = 0.0


def _no_anchor(options) -> None:
    options.anchor_goal = False


def run_robustness_case(case: Case, settings: Settings) -> list[Result]:
    """Plans and executes one case; a method ending in ``/raw`` learns and plans with the
    robust steps off."""
    try:
        ctx = context(case, settings)
    except ValueError as exc:  # robust learning refused the set (no consensus of 3)
        return [Result(case, "refused", "", 0.0, {}, message=str(exc))]
    if not case.method.endswith("/raw"):
        return [plan_and_execute(case, ctx, settings.execute)]
    if not hasattr(ctx, "raw_skills"):
        ctx.raw_skills = {c: learn(d, c, _RAW) for c, d in sorted(ctx.demonstrations.items())}
    return [plan_and_execute(case, ctx, settings.execute, skills=ctx.raw_skills,
                             adjust=_no_anchor)]


def run_robustness(starts: int | None = None, seed: int = 0, jobs: int = 1, scene_path=None,
                   bundle_dir=None, out: str | Path | None = None, quiet: bool = False,
                   work_dir: str | Path | None = None, sweep: dict | None = None,
                   methods: Sequence[str] = METHODS) -> dict:
    """The sweep (see the module docstring): `starts` per cylinder (GCO-near) and per target
    cell (GCOT), default 5 and 3. Perturbed bundles are written under `work_dir` (default next
    to `out`, else ./robustness_bundles)."""
    import tempfile

    from ..demos import default_bundle
    from ..worksite import load_worksite

    worksite = load_worksite(scene_path)
    ideal = Path(bundle_dir) if bundle_dir else default_bundle().with_name("demos_ideal")
    bundle = load_bundle(ideal / "demos.npz" if ideal.is_dir() else ideal)
    sweep = sweep or SWEEP
    root = Path(work_dir) if work_dir else Path(tempfile.mkdtemp(prefix="gco_robustness_"))
    starts1, starts2 = (starts or 5), (starts or 3)
    # cells the robot cannot seat a tile in or start under are skipped and counted
    checker = SceneChecker(worksite)
    targets, skipped = usable_cells(worksite, worksite.target_cells, "target", checker=checker)
    targets = targets[:3]
    demo_cells, bad = usable_cells(worksite, sorted({tuple(c) for c in bundle.cells}),
                                   "demonstration", checker=checker)
    skipped += bad
    cases, where = [], []
    for kind, levels in sweep.items():
        for level in levels:
            directory = root / f"{kind}_{level}"
            directory.mkdir(parents=True, exist_ok=True)
            save_set(directory, *perturbed_set(bundle, kind, level, seed))
            try:
                skills = learn_bundle(directory)
            except ValueError:  # no consensus: robust learning refuses (its cases say so)
                skills = {c: learn(d, c, _RAW) for c, d in _load(directory).items()}
            skills = {c: sk for c, sk in skills.items() if c in demo_cells}
            batch = []
            for method in methods:
                for setting in SETTINGS:
                    name = method if setting == "robust" else f"{method}/raw"
                    if method.startswith("GCO-"):
                        batch += phase1_cases(skills, [name], starts1, seed)
                    else:
                        batch += phase2_cases(skills, worksite, [name], starts2, seed,
                                              targets=targets)
            for c in batch:
                c.index = len(cases)
                cases.append(c)
                where.append((kind, level, str(directory)))
    results: list[Result] = []
    progress = None if quiet else Progress("robustness")
    done = 0
    for directory in dict.fromkeys(w[2] for w in where):  # one bundle (context) at a time
        mine = [c for c, w in zip(cases, where) if w[2] == directory]
        settings = Settings(scene_path=None if scene_path is None else str(scene_path),
                            bundle_dir=directory)
        tick = None if progress is None else (lambda d, t, base=done: progress(base + d, len(cases)))
        results += run_cases(run_robustness_case, mine, settings, jobs, tick)
        done += len(mine)
    labels = {c.index: (k, lv) for c, (k, lv, _) in zip(cases, where)}
    methods_out, rows = {}, []
    for (kind, level) in dict.fromkeys(labels.values()):
        rs = [r for r in results if labels[r.case.index] == (kind, level)]
        for method, s in summarize(rs).items():
            methods_out[f"{kind} {level} {method}"] = s
            rows.append(dict(kind=kind, level=level, method=method.split("/")[0],
                             setting="raw" if method.endswith("/raw") else "robust",
                             success_rate=s["success_rate"], cases=s["cases"]))
    data = {"experiment": "robustness", "seed": seed, "methods": methods_out, "sweep": rows,
            "skipped_cells": skipped_record(skipped),
            "cases": [dict(r.as_dict(), kind=labels[r.case.index][0],
                           level=labels[r.case.index][1]) for r in results]}
    if not quiet:
        print(format_sweep(rows))
    if out:
        write_json(out, data)
        sweep_figure(rows, Path(out).with_suffix(".png"))
    return data


def _load(directory):
    from ..demos import load_demonstrations

    return load_demonstrations(directory)


def format_sweep(rows: list[dict]) -> str:
    head = f"{'kind':<9} {'level':>10} {'method':<9} {'robust %':>9} {'raw %':>7} {'cases':>6}"
    lines = ["robustness", head, "-" * len(head)]
    seen = {}
    for r in rows:
        seen.setdefault((r["kind"], r["level"], r["method"]), {})[r["setting"]] = r
    for (kind, level, method), by in seen.items():
        rob, raw = by.get("robust"), by.get("raw")
        lines.append(f"{kind:<9} {str(level):>10} {method:<9} "
                     f"{rob['success_rate'] if rob else float('nan'):>9.1f} "
                     f"{raw['success_rate'] if raw else float('nan'):>7.1f} "
                     f"{(rob or raw)['cases']:>6}")
    return "\n".join(lines)


def sweep_figure(rows: list[dict], path: Path) -> Path:
    """Success (%) against level, one panel per kind, one line per method and setting."""
    from ..plots import _pyplot, _save

    plt = _pyplot()
    kinds = list(dict.fromkeys(r["kind"] for r in rows))
    fig, axes = plt.subplots(1, len(kinds), figsize=(3.2 * len(kinds), 3.0), squeeze=False)
    for ax, kind in zip(axes[0], kinds):
        mine = [r for r in rows if r["kind"] == kind]
        levels = list(dict.fromkeys(r["level"] for r in mine))
        for method in dict.fromkeys(r["method"] for r in mine):
            for setting in SETTINGS:
                ys = [next((r["success_rate"] for r in mine if r["level"] == lv and
                            r["method"] == method and r["setting"] == setting), np.nan)
                      for lv in levels]
                ax.plot(range(len(levels)), ys, marker="o",
                        linestyle="-" if setting == "robust" else "--",
                        label=f"{method} {setting}")
        ax.set_xticks(range(len(levels)), [str(v) for v in levels], fontsize=7)
        ax.set_title(kind, fontsize=9)
        ax.set_ylim(-5, 105)
        ax.set_ylabel("success %")
    axes[0][0].legend(fontsize=6)
    fig.tight_layout()
    return _save(fig, path)
