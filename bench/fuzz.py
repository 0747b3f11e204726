"""A long fuzz campaign over the bound API: the cases of tests/py/fuzzkit.py, in batches, each
batch in its own process so a crash (a signal, an abort) or a hang (a batch over its time
limit) is counted instead of ending the campaign. Prints the counts by outcome class: crash,
hang, wrong (a silent wrong result), traceback, clean (a clean error), ok.

    .venv/bin/python bench/fuzz.py --cases 10000 --batch 250 --seed 0
"""

from __future__ import annotations

import argparse
import collections
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "py"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

CLASSES = ("crash", "hang", "wrong", "traceback", "clean", "ok")


def run_batch(seed: int, count: int) -> None:
    """The child: `count` cases from one seed, one JSON line per case on stdout."""
    import numpy as np

    from fuzzkit import CASES, SLOW_CASES, Context, Source, classify

    ctx = Context()
    rng = np.random.default_rng(seed)
    cases = {**CASES, **SLOW_CASES}
    names = sorted(cases)
    for i in range(count):
        name = names[int(rng.integers(len(names)))]
        outcome, detail = classify(ctx, name, Source.from_rng(rng), cases)
        print(json.dumps({"case": name, "outcome": outcome, "detail": detail[:300]}), flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=10000)
    ap.add_argument("--batch", type=int, default=250)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per batch")
    ap.add_argument("--child", nargs=2, type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        run_batch(*args.child)
        return 0
    from _bench import machine

    counts: collections.Counter = collections.Counter()
    by_case: dict = collections.defaultdict(collections.Counter)
    examples: dict = {}
    t0 = time.perf_counter()
    done = batch = 0
    while done < args.cases:
        n = min(args.batch, args.cases - done)
        seed = args.seed * 1_000_003 + batch
        cmd = [sys.executable, __file__, "--child", str(seed), str(n)]
        try:
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
            out, failed = r.stdout, r.returncode != 0
            reason = "crash" if failed else ""
        except subprocess.TimeoutExpired as exc:
            out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
            failed, reason = True, "hang"
        seen = 0
        for line in out.splitlines():
            if not line.startswith("{"):
                continue
            rec = json.loads(line)
            counts[rec["outcome"]] += 1
            by_case[rec["case"]][rec["outcome"]] += 1
            if rec["outcome"] in ("wrong", "traceback"):
                examples.setdefault((rec["case"], rec["outcome"]), rec["detail"])
            seen += 1
        if failed:  # the case that was running when the process died or stalled
            counts[reason] += 1
            examples.setdefault(("batch", reason), f"seed {seed} after {seen} cases: "
                                f"{(r.stderr if reason == 'crash' else '')[-300:]}")
            seen += 1
        done += max(seen, 1) if failed else n
        batch += 1
    total = sum(counts.values())
    print(f"fuzz campaign: {total} cases in {batch} batches, seed {args.seed}, "
          f"{time.perf_counter() - t0:.0f} s; machine {machine()}")
    print("  " + ", ".join(f"{c} {counts[c]}" for c in CLASSES))
    for name in sorted(by_case):
        print(f"  {name:22s} " + ", ".join(f"{c} {by_case[name][c]}" for c in CLASSES
                                           if by_case[name][c]))
    for (name, outcome), detail in sorted(examples.items()):
        print(f"  example {outcome} in {name}: {detail}")
    return 0 if not any(counts[c] for c in CLASSES[:4]) else 1


if __name__ == "__main__":
    sys.exit(main())
