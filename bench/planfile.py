"""What the plan file's schema check costs: loading a plan of N waypoints (JSON and NPZ) with
and without it. For JSON the check and the parse are one pass (pydantic parses the file), so
its cost is that pass against a plain json.loads of the same bytes; for NPZ it is the
validation of the file's content against the rest of the load.

    .venv/bin/python bench/planfile.py [--waypoints 2000] [--runs 15]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "py"))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--waypoints", type=int, default=2000)
    ap.add_argument("--runs", type=int, default=15)
    args = ap.parse_args()
    from _bench import machine, median_ms
    from plans import approved_plan

    from gco import planschema
    from gco.planfile import load_plan, save_plan, to_dict
    from gco.timing import trajectory

    d = Path(tempfile.mkdtemp())
    rec = load_plan(approved_plan(d)[0])
    # the real plan's joint path resampled to the size asked for, timed as plans are
    s = np.linspace(0, 1, len(rec.joints))
    u = np.linspace(0, 1, args.waypoints)
    q = np.column_stack([np.interp(u, s, rec.joints[:, j]) for j in range(rec.joints.shape[1])])
    rec.joints = q
    rec.poses = np.tile(rec.poses[:1], (len(q), 1))
    rec.critical_indices = [i for i in rec.critical_indices if i < len(q)]
    rec.trajectory = trajectory(q, rec.trajectory.limits)
    out = {}
    for ext in (".json", ".npz"):
        path = save_plan(d / f"plan{ext}", rec)
        total = median_ms(lambda: load_plan(path), args.runs)
        if ext == ".json":
            data = path.read_bytes()
            plain = median_ms(lambda: json.loads(data), args.runs)
            checked = median_ms(lambda: planschema.PlanFile.model_validate_json(data), args.runs)
            schema = max(checked - plain, 0.0)
            out[f"{ext} parse"] = dict(json_loads_ms=round(plain, 2),
                                       pydantic_parse_and_check_ms=round(checked, 2))
        else:
            content = to_dict(load_plan(path))
            schema = median_ms(lambda: planschema.PlanFile.model_validate(content), args.runs)
        out[ext] = dict(bytes=path.stat().st_size, load_ms=round(total, 2),
                        schema_ms=round(schema, 2), share=round(schema / total, 3))
    print(json.dumps({"machine": machine(), "waypoints": args.waypoints, "runs": args.runs,
                      "median": out}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
