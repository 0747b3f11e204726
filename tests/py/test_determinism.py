"""A plan depends only on its inputs: not on the thread, on what that thread or process planned
before, or on how many processes an experiment runs in."""

import threading

import numpy as np
import pytest

import gco
from gco.experiments.runner import Settings, run_cases
from gco.experiments.tables import phase2_cases, run_table_case
from gco.skill import learn_bundle, planner_options
from gco.starts import phase2_starts
from gco.worksite import load_worksite

THREADS, ROUNDS = 4, 5


@pytest.fixture(scope="module")
def setup():
    site = load_worksite()
    skills = learn_bundle(gco.demos.default_bundle())
    robot = site.robot()
    planner = gco.Planner(robot, site.fcl_scene(robot))
    cell = (2, 5)
    _, target = site.cell_target(*cell)
    skill = skills[site.demonstration_cell_for(*cell)]
    starts = phase2_starts(site, cell, 3, seed=7)
    return site, planner, skill.aligned, starts, target


def _plan_all(planner, aligned, starts, target, options, order):
    return {i: planner.plan(aligned, starts[i], target, options) for i in order}


def test_threads_and_call_history_give_the_serial_bits(setup):
    site, planner, aligned, starts, target = setup
    options = planner_options("GCOT", site, 3)
    serial = _plan_all(planner, aligned, starts, target, options, range(len(starts)))
    results, errors = [], []

    def worker(k):
        try:
            # Every thread its own order, and half of them their own Planner copy.
            mine = planner
            if k % 2:
                robot = site.robot()
                mine = gco.Planner(robot, site.fcl_scene(robot))
            for r in range(ROUNDS):
                order = np.roll(np.arange(len(starts)), k + r)
                results.append(_plan_all(mine, aligned, starts, target, options, order))
        except Exception as exc:  # noqa: BLE001 - reported below, not lost in the thread
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert len(results) == THREADS * ROUNDS
    differing = 0
    for got in results:
        for i, plan in got.items():
            same = (np.array_equal(plan.joints, serial[i].joints)
                    and np.array_equal(plan.poses, serial[i].poses)
                    and plan.status == serial[i].status)
            differing += not same
    assert differing == 0, f"{differing} of {len(results) * len(starts)} plans differ"


def _without_timings(results):
    out = []
    for r in results:
        d = r.as_dict()
        for k in ("plan_ms", "times", "demonstrate_s"):
            d.pop(k, None)
        out.append(d)
    return out


def test_experiment_results_do_not_depend_on_jobs():
    site = load_worksite()
    skills = learn_bundle(gco.demos.default_bundle())
    cases = phase2_cases(skills, site, ["GCOT"], starts=2, seed=3, targets=[(2, 5), (5, 2)])
    one = run_cases(run_table_case, cases, Settings(), jobs=1)
    two = run_cases(run_table_case, cases, Settings(), jobs=2, chunksize=1)
    assert _without_timings(one) == _without_timings(two)
