"""Benchmark of step 1 (preprocessing): m = 4 demos of ~3,000 raw samples -> n = 1,500.

Prints medians in milliseconds per stage (timed through the Python bindings, so binding
overhead is included) and machine info; ``--json PATH`` writes the same figures.

    PYTHONPATH=python python bench/preprocessing.py [--runs 15] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform

import numpy as np

import gco
from _bench import median_ms, cpu_model


def tile_demo(seed: int, raw: int) -> gco.Demonstration:
    """A ceiling-tile-like motion: idle, lift, tilt the tile in place, rise and insert; noisy."""
    rng = np.random.default_rng(seed)
    idle = int(rng.integers(100, 300))
    moving = raw - idle
    s = np.linspace(0.0, 1.0, moving) ** rng.uniform(0.7, 1.3)  # each demo its own timing
    s = np.concatenate([np.zeros(idle), s])
    lift = np.clip(s / 0.45, 0, 1)
    rise = np.clip((s - 0.55) / 0.45, 0, 1)
    tilt = np.clip((s - 0.45) / 0.1, 0, 1)  # position holds while the tile tilts
    start = np.array([0.6, -0.4, 0.3]) + rng.normal(0, 0.02, 3)
    mid = np.array([0.2, 0.1, 1.6]) + rng.normal(0, 0.02, 3)
    end = np.array([0.0, 0.3, 2.3])
    pos = start + np.outer(lift, mid - start) + np.outer(rise, end - mid)
    pos[:, 0] += 0.05 * np.sin(np.pi * s)
    pos[idle:] += rng.normal(0, 2e-4, size=(moving, 3))
    angle = 1.1 * tilt + rng.normal(0, 1e-4, raw) * (s > 0)
    half = angle / 2
    quat = np.stack([np.sin(half), np.zeros(raw), np.zeros(raw), np.cos(half)], axis=1)
    return gco.Demonstration(np.arange(raw) / 100.0, pos, quat)






def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    parser.add_argument("--raw", type=int, default=3000, help="raw samples per demo (about)")
    parser.add_argument("--samples", type=int, default=1500)
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args()

    m, n = 4, args.samples
    demos = [tile_demo(k, args.raw + 37 * k) for k in range(m)]
    opts = gco.PreprocessOptions(samples=n)
    paper = gco.PreprocessOptions(samples=n)
    paper.smooth = False
    paper.reject_outliers = False
    still = [gco.remove_idle(d, opts.idle_position, opts.idle_angle) for d in demos]
    keys = [gco.rdp_keypoints(d, opts.eps_position, opts.eps_angle) for d in still]
    resampled = [gco.resample(d, n, k, opts.angle_scale) for d, k in zip(still, keys)]
    a, b = resampled[0].positions, resampled[1].positions

    figures = {
        "remove_idle_per_demo_ms": median_ms(
            lambda: [gco.remove_idle(d, opts.idle_position, opts.idle_angle) for d in demos],
            args.runs) / m,
        "rdp_per_demo_ms": median_ms(
            lambda: [gco.rdp_keypoints(d, opts.eps_position, opts.eps_angle) for d in still],
            args.runs) / m,
        "resample_per_demo_ms": median_ms(
            lambda: [gco.resample(d, n, k, opts.angle_scale) for d, k in zip(still, keys)],
            args.runs) / m,
        "dtw_per_pair_ms": median_ms(lambda: gco.dtw(a, b), args.runs),
        "dtw_per_pair_band100_ms": median_ms(lambda: gco.dtw(a, b, 100), args.runs),
        "align_medoid_ms": median_ms(lambda: gco.align(resampled), args.runs),
        "smooth_per_demo_ms": median_ms(lambda: [gco.smooth(d) for d in demos], args.runs) / m,
        "preprocess_total_ms": median_ms(lambda: gco.preprocess(demos, opts), args.runs),
        # the paper's steps alone (no smoothing, no outlier rejection): the cost before them
        "preprocess_paper_steps_ms": median_ms(lambda: gco.preprocess(demos, paper), args.runs),
    }
    figures["robust_over_paper_steps"] = (figures["preprocess_total_ms"]
                                          / figures["preprocess_paper_steps_ms"])
    out = gco.preprocess(demos, opts)
    info = {
        "machine": platform.machine(),
        "cpu": cpu_model(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "gco": gco.__version__,
        "runs": args.runs,
        "m": m,
        "raw_samples": [int(x) for x in out.report.raw_samples],
        "idle_removed": [int(x) for x in out.report.idle_removed],
        "keypoints": [int(x) for x in out.report.keypoints],
        "n": n,
        "dtw_cells": int(n * n),
    }
    print(f"gco preprocessing benchmark: m = {m}, raw = {info['raw_samples']}, n = {n}")
    print(f"machine: {info['cpu']} ({info['cpus']} CPUs, {info['machine']}), "
          f"Python {info['python']}, numpy {info['numpy']}; median of {args.runs} runs")
    print(f"idle removed {info['idle_removed']}, key points {info['keypoints']}")
    for key, value in figures.items():
        print(f"  {key:28s} {value:9.3f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"figures_ms": figures, **figures, "info": info}, f, indent=2)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
