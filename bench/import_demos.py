"""Importing a recording: a ROS 2 bag of geometry_msgs/PoseStamped at 100 Hz (written here by
rosbags' own writer, sqlite3), through gco import-demos' reader, splitter and CSV writer.

    .venv/bin/python bench/import_demos.py [--minutes 10] [--runs 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))


def write_bag(path: Path, n: int) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    with Writer(path, version=8) as w:
        conn = w.add_connection("/tool/pose", "geometry_msgs/msg/PoseStamped", typestore=ts)
        for k in range(n):
            t = 1000.0 + k * 0.01
            ns = int(round(t * 1e9))
            msg = T["geometry_msgs/msg/PoseStamped"](
                header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
                    sec=ns // 10**9, nanosec=ns % 10**9), frame_id="tracker"),
                pose=T["geometry_msgs/msg/Pose"](
                    position=T["geometry_msgs/msg/Point"](x=np.sin(t), y=np.cos(t), z=2.0),
                    orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)))
            w.write(conn, ns, ts.serialize_cdr(msg, conn.msgtype))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    from _bench import machine

    from gco.recorders import import_demos

    d = Path(tempfile.mkdtemp())
    n = int(args.minutes * 60 * 100)
    write_bag(d / "bag", n)
    times = []
    for k in range(args.runs):
        t0 = time.perf_counter()
        done = import_demos([d / "bag"], (3, 5), d / f"out{k}", topic="/tool/pose",
                            split_gap=1.0)
        times.append(time.perf_counter() - t0)
    print(json.dumps({"machine": machine(), "messages": n, "runs": args.runs,
                      "import_s": {"median": round(statistics.median(times), 3),
                                   "min": round(min(times), 3), "max": round(max(times), 3)},
                      "demonstrations": len(done.paths)}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
