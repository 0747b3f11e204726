"""Where many independent jobs run: in this process, in local processes, or as Ray tasks. The
experiments' cases (gco.experiments) and a room's cells (gco.roomrun, gco.stations) run
through :func:`run_cases`; :class:`Progress` shows how far they are."""

from __future__ import annotations

import sys
import time
from typing import Any, Callable, Sequence

CaseFunction = Callable[[Any, Any], list]


def _call(args) -> list:
    fn, case, settings = args
    return fn(case, settings)


EXECUTORS = ("local", "ray")


def run_cases(fn: CaseFunction, cases: Sequence, settings: Any, jobs: int = 1,
              progress: Callable[[int, int], None] | None = None, chunksize: int = 2,
              executor: str = "local", address: str | None = None) -> list:
    """The results of `fn(case, settings)` for every case, in the cases' order; `fn` must be a
    module-level function (it is pickled).

    executor "local": in this process (jobs 1) or in `jobs` spawned processes, each with its
    own contexts. "ray": as Ray tasks, on a local Ray instance of `jobs` CPUs or on the cluster
    at `address` (``pip install gco[cluster]``); each Ray worker keeps its contexts as a local
    process does. Every case is seeded by itself, so the results do not depend on where it ran.
    """
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {EXECUTORS}, got {executor!r}")
    args = [(fn, c, settings) for c in cases]
    results: list = []

    def collect(i: int, r: list) -> None:
        results.extend(r)
        if progress:
            progress(i + 1, len(args))

    if executor == "ray":
        for i, r in enumerate(_ray_map(args, jobs, address)):
            collect(i, r)
    elif jobs <= 1:
        for i, a in enumerate(args):
            collect(i, _call(a))
    else:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(jobs) as pool:
            for i, r in enumerate(pool.imap(_call, args, chunksize=chunksize)):
                collect(i, r)
    return results


def _ray_map(args: list, jobs: int, address: str | None):
    """_call over args as Ray tasks, yielded in order as they finish in order."""
    try:
        import ray
    except ImportError:
        raise RuntimeError("--executor ray needs Ray: pip install 'gco[cluster]'") from None
    own = not ray.is_initialized()
    if own:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=max(1, int(jobs)), include_dashboard=False, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(_call)
        refs = [task.remote(a) for a in args]
        for ref in refs:
            yield ray.get(ref)
    finally:
        if own:
            ray.shutdown()


class Progress:
    """Progress of a run on stderr (tqdm): a live bar on a terminal; elsewhere (a log file, a
    pipe, CI) one plain line per tenth of the cases, never carriage-return updates."""

    def __init__(self, label: str, stream=None, lines: int = 10):
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.lines = max(1, int(lines))
        self.t0 = time.perf_counter()
        self.bar = None
        self.said = 0
        isatty = getattr(self.stream, "isatty", None)
        self.live = bool(isatty and isatty())

    def __call__(self, done: int, total: int) -> None:
        from tqdm import tqdm

        if self.live:
            if self.bar is None:
                self.bar = tqdm(total=total, desc=self.label, file=self.stream, unit="case",
                                dynamic_ncols=True)
            self.bar.update(done - self.bar.n)
            if done >= total:
                self.bar.close()
            return
        step = max(1, -(-total // self.lines))  # ceil: at most `lines` lines
        if done >= total or done - self.said >= step:
            self.said = done
            text = tqdm.format_meter(done, total, time.perf_counter() - self.t0,
                                     prefix=self.label, unit="case", ncols=80, ascii=True)
            self.stream.write(text.strip() + "\n")
            self.stream.flush()
