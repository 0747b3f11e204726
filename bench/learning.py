"""Benchmark of the learning core: preprocessing, GC encoding, reproduction, orientation constraint.

m = 4 tile-installation demonstrations of about 3,000 raw samples (bench/preprocessing.py's
generator: idle, lift, tilt in place, rise and insert) preprocessed to n = 1,500, then the GC
stages on that aligned set. Without gco.preprocess (or with --synthetic) the GC stages run on a
synthetic aligned set instead. Prints medians in ms; --json PATH writes them.

    PYTHONPATH=python python bench/learning.py [--repeat 30] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform

import importlib.util
import pathlib

import numpy as np
from scipy.spatial.transform import Rotation

import gco
from _bench import median_ms


def tile_demos(m: int, raw: int):
    """The preprocessing benchmark's tile demonstrations (one generator for both scripts)."""
    path = pathlib.Path(__file__).with_name("preprocessing.py")
    spec = importlib.util.spec_from_file_location("gco_bench_preprocessing", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return [mod.tile_demo(k, raw + 37 * k) for k in range(m)]


def aligned_demos(m: int, n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    u = np.linspace(0.0, 1.0, n)
    axis = np.c_[1.2 * np.sin(1.5 * u), 0.6 * u**2, 0.8 + 1.6 * u - 0.4 * np.sin(3 * u)]
    spread = 0.15 * np.sin(np.pi * np.minimum(u / 0.9, 1.0)) + 0.005  # narrows to the target
    pos = np.empty((m, n, 3))
    quat = np.empty((m, n, 4))
    for i in range(m):
        offset = rng.normal(size=3)
        wobble = np.c_[np.sin(4 * u + i), np.cos(3 * u + 2 * i), np.sin(5 * u - i)]
        pos[i] = axis + spread[:, None] * (offset + 0.3 * wobble)
        tilt = np.c_[0.4 * np.sin(2 * u + 0.2 * i), 0.3 * (1 - u) * (i - 1.5) * 0.2, 0.8 * u]
        quat[i] = Rotation.from_rotvec(tilt).as_quat()
    return pos, quat




def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--m", type=int, default=4)
    ap.add_argument("--n", type=int, default=1500)
    ap.add_argument("--repeat", type=int, default=30)
    ap.add_argument("--raw", type=int, default=3000, help="raw samples per demo (about)")
    ap.add_argument("--synthetic", action="store_true", help="skip preprocessing")
    ap.add_argument("--json", metavar="PATH")
    args = ap.parse_args()

    pre = {}
    source = "synthetic aligned set"
    if hasattr(gco, "preprocess") and not args.synthetic:
        demos = tile_demos(args.m, args.raw)
        opts = gco.PreprocessOptions(samples=args.n)
        still = [gco.remove_idle(d, opts.idle_position, opts.idle_angle) for d in demos]
        keys = [gco.rdp_keypoints(d, opts.eps_position, opts.eps_angle) for d in still]
        resampled = [gco.resample(d, args.n, k, opts.angle_scale) for d, k in zip(still, keys)]
        a, b = resampled[0].positions, resampled[1].positions
        m = args.m
        pre = {
            "rdp_per_demo": median_ms(
                lambda: [gco.rdp_keypoints(d, opts.eps_position, opts.eps_angle) for d in still],
                args.repeat) / m,
            "resample_per_demo": median_ms(
                lambda: [gco.resample(d, args.n, k, opts.angle_scale) for d, k in zip(still, keys)],
                args.repeat) / m,
            "dtw_per_pair": median_ms(lambda: gco.dtw(a, b), args.repeat),
            "preprocess_total": median_ms(lambda: gco.preprocess(demos, opts), args.repeat),
        }
        aligned = gco.preprocess(demos, opts).aligned
        pos, quat = aligned.positions, aligned.orientations
        source = f"tile demos {[len(d) for d in demos]} raw samples, preprocessed"
    else:
        pos, quat = aligned_demos(args.m, args.n)
    gc = gco.GeneralizedCylinder.encode(pos, quat)
    p0 = gc.axis[0] + 0.5 * (pos[0, 0] - gc.axis[0])
    rep = gco.reproduce(gc, p0)
    # Installation plane at the target height; the half diagonal chosen so that the near-plane
    # run holds at least 204 waypoints (Table 2's largest k).
    target = gc.axis[-1]
    dist = np.sort(np.abs(rep.positions[:, 2] - target[2]))
    half_diagonal = float(dist[min(len(dist) - 1, 400)])
    plane = dict(policy=gco.CriticalPolicy.NearPlane, plane_point=target, plane_normal=[0, 0, 1],
                 component_half_diagonal=half_diagonal, trajectory=rep)
    near_count = len(gco.critical_orientations(gc, **plane)) - 1

    start_q, final_q = quat[0, 0], quat[0, -1]

    def crit(**kw):
        return gco.critical_orientations(gc, **kw)

    stages = {
        "encode": lambda: gco.GeneralizedCylinder.encode(pos, quat),
        "reproduce": lambda: gco.reproduce(gc, p0),
        "insertion_point": lambda: gco.insertion_point(gc),
        "critical_1": lambda: crit(trajectory=rep),
        "critical_10": lambda: crit(k=10, **plane),
        "critical_100": lambda: crit(k=100, **plane),
        "critical_204": lambda: crit(k=204, **plane),
        "critical_every_section": lambda: crit(policy=gco.CriticalPolicy.EverySection, trajectory=rep),
    }
    every = crit(policy=gco.CriticalPolicy.EverySection, trajectory=rep)
    stages["profile_every_section"] = lambda: gco.orientation_profile(len(rep), start_q, every, final_q)

    def pipeline():
        g = gco.GeneralizedCylinder.encode(pos, quat)
        r = gco.reproduce(g, p0)
        c = gco.critical_orientations(g, policy=gco.CriticalPolicy.EverySection, trajectory=r)
        gco.orientation_profile(len(r), start_q, c, final_q)

    stages["encode+reproduce+every_section+profile"] = pipeline

    results = dict(pre)
    results.update({name: median_ms(fn, args.repeat) for name, fn in stages.items()})
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    machine = {
        "platform": platform.platform(),
        "processor": cpu,
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "gco": gco.__version__,
    }
    print(f"gco learning benchmark: m={args.m}, n={args.n}, median of {args.repeat} runs; {source}")
    print(f"  insertion point {gco.insertion_point(gc)}, near-plane waypoints {near_count} "
          f"(half diagonal {half_diagonal:.3f} m)")
    print("  " + ", ".join(f"{k}={v}" for k, v in machine.items()))
    for name, ms in results.items():
        print(f"  {name:42s} {ms:9.3f} ms")
    print("  (paper's MATLAB: 11.25 s per case with 1 critical orientation, 184.91 s with 204)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"m": args.m, "n": args.n, "repeat": args.repeat, "unit": "ms", "source": source,
                       "near_plane_waypoints": near_count, "machine": machine,
                       "stages_ms": results}, f, indent=2)


if __name__ == "__main__":
    main()
