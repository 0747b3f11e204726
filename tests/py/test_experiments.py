"""The experiment harness's plumbing: its progress report and its records."""

import io

import numpy as np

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
