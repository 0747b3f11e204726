"""The stations of a room: the distinct reference checks (the grid and slab alone), the room's
own checks of the chosen stations' pairs and feeds, and the exact set cover (scipy's milp),
timed over several runs on the bundled office (or ROOM).

    .venv/bin/python bench/room.py [ROOM] [--runs 3] [--jobs 2]

The whole room (plans and execution too) is `gco room ROOM --out DIR --jobs 2`, which prints
its own plan_s and execute_s."""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("room", nargs="?", default=None)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    from _bench import machine

    from gco.room import load_room
    from gco.stations import choose_stations, coverage

    times, out = [], {}
    for _ in range(args.runs):
        room = load_room(args.room)
        t0 = time.perf_counter()
        cov, verifier = coverage(room, jobs=args.jobs)
        t1 = time.perf_counter()
        cover, assignment = choose_stations(room, cov, verifier)
        t2 = time.perf_counter()
        times.append((t1 - t0, t2 - t1, t2 - t0))
        out = dict(room=room.name, cells=len(room.cells), installable=len(room.installable),
                   candidates=len(cov.candidates), reference_checks=cov.checks,
                   room_checks=cov.room_checks, cover_rounds=cover.rounds,
                   stations=len(cover.stations), lower_bound=cover.lower_bound,
                   optimal=cover.optimal, covered=len(assignment))
    med = [statistics.median(t[i] for t in times) for i in range(3)]
    out.update(runs=args.runs, jobs=args.jobs, coverage_s=round(med[0], 2),
               cover_s=round(med[1], 2), stations_s=round(med[2], 2),
               stations_s_all=[round(t[2], 2) for t in times], machine=machine())
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
