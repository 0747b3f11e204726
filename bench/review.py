"""What the review page costs: for a plan of N waypoints (the bundled skill's plan resampled to
N and timed as plans are) and for a whole cycle planned by `gco plan`: the review model (load,
FK of every frame, the FCL distances), the page's size (the static HTML an approval writes)
and the time until the page is ready to interact with in headless Chromium (Debian's, WebGL
through SwiftShader), from navigation to the first frame drawn and the controls live: its wall
time (which the machine's other load stretches; the load average is printed) and the CPU time
the browser spent on it (which it does not).

    .venv/bin/python bench/review.py [--waypoints 2000] [--runs 5]

The target (issue 22): ready in <= 3 s for a 2,000-waypoint plan; the static HTML <= 5 MB.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "py"))

ARGS = ["--headless=new", "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--no-sandbox"]


def resampled_plan(directory: Path, waypoints: int) -> Path:
    """The approved bundled plan's joint path resampled to `waypoints`, re-timed, saved."""
    from plans import approved_plan

    from gco.planfile import approve, load_plan, save_plan
    from gco.timing import trajectory
    from gco.worksite import load_worksite

    rec = load_plan(approved_plan(directory)[0])
    s = np.linspace(0, 1, len(rec.joints))
    u = np.linspace(0, 1, waypoints)
    q = np.column_stack([np.interp(u, s, rec.joints[:, j]) for j in range(rec.joints.shape[1])])
    robot = load_worksite(rec.bindings["scene"]["path"]).robot()
    rec.joints, rec.poses = q, np.asarray(robot.forward_kinematics(q), float)
    rec.critical_indices = [i for i in rec.critical_indices if i < len(q)]
    rec.trajectory = trajectory(q, rec.trajectory.limits)
    approve(rec, "rejected")
    return save_plan(directory / f"plan_{waypoints}.json", rec)


def cycle_plan(directory: Path) -> Path:
    out = directory / "cycle.json"
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=str(root / "python"))
    r = subprocess.run([sys.executable, "-m", "gco.cli", "plan", "--cell", "2,5", "--out",
                        str(out), "--approve", "no"], env=env, capture_output=True, text=True)
    if not out.is_file():  # exit 1 is "planned, not approved": what --approve no asks for
        raise RuntimeError(f"gco plan failed: {r.stderr.strip()}")
    return out


def browser_cpu_s() -> float:
    """CPU seconds (user + system) used so far by this process's descendants that still run:
    Playwright's driver and Chromium's processes. A figure the machine's other load does not
    change, beside the wall time that it does."""
    parent, cpu = {}, {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            f = (d / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parent[int(d.name)] = int(f[1])
        cpu[int(d.name)] = (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")
    me = os.getpid()

    def descends(pid: int) -> bool:
        while pid > 1:
            pid = parent.get(pid, 0)
            if pid == me:
                return True
        return False

    return sum(c for pid, c in cpu.items() if descends(pid))


def measure(browser, path: Path, runs: int) -> dict:
    from _bench import median_ms

    from gco.planfile import load_plan
    from gco.review import ReviewServer, review_model, write_static_html
    from gco.worksite import load_worksite

    rec = load_plan(path)
    ws = load_worksite(rec.bindings["scene"]["path"])
    model_ms = median_ms(lambda: review_model(load_plan(path), ws), runs)
    t0 = time.perf_counter()
    server = ReviewServer(path, ws, port=0).start()
    start_ms = 1e3 * (time.perf_counter() - t0)  # load, model and page text: before a URL
    page_bytes = write_static_html(path, model=server.model).stat().st_size
    ready, inner, cpu = [], [], []
    try:
        for _ in range(runs + 1):  # the first warms the browser's caches of the script
            page = browser.new_page(viewport={"width": 1100, "height": 750})
            c, t = browser_cpu_s(), time.perf_counter()
            page.goto(server.url)
            page.wait_for_selector("body[data-ready='1']", timeout=120_000)
            ready.append(1e3 * (time.perf_counter() - t))
            cpu.append(browser_cpu_s() - c)
            inner.append(page.evaluate("window.gcoTimes"))
            page.close()
    finally:
        server.close()
    ready, inner, cpu = ready[1:], inner[1:], cpu[1:]
    steps = {k: round(float(np.median([i[k] for i in inner])), 1) for k in inner[0]}
    return dict(waypoints=len(rec.joints), trajectory_samples=len(rec.trajectory.time),
                frames=len(server.model["times"]), model_ms=round(model_ms, 1),
                serve_start_ms=round(start_ms, 1), static_html_bytes=page_bytes,
                page_ready_ms_median=round(float(np.median(ready)), 1),
                page_ready_ms_all=[round(r) for r in ready], page_steps_ms_median=steps,
                page_ready_browser_cpu_s_median=round(float(np.median(cpu)), 2),
                ready_to_interact_ms=round(start_ms + float(np.median(ready)), 1))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--waypoints", type=int, default=2000)
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    from _bench import machine

    d = Path(tempfile.mkdtemp())
    plans = {f"skill resampled to {args.waypoints}": resampled_plan(d, args.waypoints),
             "whole cycle (gco plan --cell 2,5)": cycle_plan(d)}
    out = {}
    with sync_playwright() as pw:
        t = time.perf_counter()
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        launch_ms = 1e3 * (time.perf_counter() - t)
        try:
            for name, path in plans.items():
                out[name] = measure(browser, path, args.runs)
        finally:
            browser.close()
    print(json.dumps({"machine": machine(), "load_average": os.getloadavg(),
                      "runs": args.runs, "browser_launch_ms": round(launch_ms),
                      "median": out}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
