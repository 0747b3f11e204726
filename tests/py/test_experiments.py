"""The experiment harness's plumbing: its progress report, its records, its executors."""

import io

import numpy as np
import pytest

from gco.experiments.records import Case, Result
from gco.experiments.runner import Progress


def test_progress_in_a_log_file_is_a_few_plain_lines():
    log = io.StringIO()  # not a terminal
    p = Progress("phase2", stream=log)
    for done in range(1, 451):
        p(done, 450)
    text = log.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    assert 2 <= len(lines) <= 11
    assert lines[-1].startswith("phase2") and "450/450" in lines[-1]


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_on_a_terminal_is_one_live_bar():
    tty = _Terminal()
    p = Progress("hitl", stream=tty)
    for done in range(1, 4):
        p(done, 3)
    assert "\r" in tty.getvalue() and "3/3" in tty.getvalue()
    assert tty.getvalue().count("\n") <= 1


def test_records_as_json():
    case = Case(7, "GCOT", (3, 5), (2, 5), np.arange(7.0), 11)
    d = Result(case, "success", "Ok", 1.5, {"plan_ms": 1.5}).as_dict()
    # an unrefined result of the experiment's own scene: no refinement fields, no scene
    assert set(d) == {"status", "plan_status", "plan_ms", "times", "volumetric_difference",
                      "message", "predicted_collision", "case"}
    assert d["case"] == {"index": 7, "method": "GCOT", "skill_cell": [3, 5],
                         "target_cell": [2, 5], "start": list(range(7)), "seed": 11}
    refined = Result(Case(7, "GCOT+HITL", (3, 5), (2, 5), np.zeros(7), 11,
                          scene="/somewhere/cable_tray.toml"),
                     "collided", "Collision", 2.0, {}, predicted_collision="tile hit duct",
                     refinement=[{"round": 0}], rounds=1)
    d = refined.as_dict()
    assert refined.predicted and d["rounds"] == 1 and d["refinement"] == [{"round": 0}]
    assert d["case"]["scene"] == "cable_tray.toml"


def _timeless(results):
    """A result's record without its timings (the only thing that may differ by machine)."""
    out = []
    for r in results:
        d = r.as_dict()
        d.pop("plan_ms"), d.pop("times")
        out.append(d)
    return out


@pytest.mark.slow
def test_a_tiny_experiment_on_local_ray_gives_exactly_the_local_results(worksite, skills):
    pytest.importorskip("ray", reason="Ray is optional: pip install 'gco[cluster]'")
    from gco.experiments import phase2_cases, run_cases
    from gco.experiments.runner import Settings
    from gco.experiments.tables import run_table_case

    cases = phase2_cases(skills, worksite, ["GCOT", "GCT"], starts=1, seed=3,
                         targets=[(2, 5), (5, 2)])
    settings = Settings()
    local = run_cases(run_table_case, cases, settings)
    ray_ = run_cases(run_table_case, cases, settings, jobs=2, executor="ray")
    assert [r.case.index for r in ray_] == [c.index for c in cases]
    assert _timeless(ray_) == _timeless(local)
    # no formality: outcomes of more than one class (GCT does not pass the grid)
    assert len({r.status for r in local}) >= 2


def test_an_unknown_executor_is_refused():
    from gco.experiments import run_cases
    from gco.experiments.runner import Settings

    with pytest.raises(ValueError, match="executor"):
        run_cases(None, [], Settings(), executor="slurm")
