"""A small plan file that passes the schema (status Collision, so no trajectory), for tests that
spoil one field of it."""

from __future__ import annotations

from gco.planfile import FORMAT

JOINTS = [f"joint_a{i}" for i in range(1, 7)]
SHA = "0" * 64


def minimal_plan_dict() -> dict:
    return {"format": FORMAT, "scene": "x", "cell": [2, 5], "joints": [[0.0] * 6] * 2,
            "poses": [[0.0] * 6 + [1.0]] * 2, "start": [0.0] * 6 + [1.0], "method": "GCOT",
            "status": "Collision", "start_case": "Outside", "base_pose": [0.0] * 6 + [1.0],
            "joint_names": list(JOINTS),
            "bindings": {"scene": {"path": "x", "sha256": SHA}, "urdf": {"path": "y", "sha256": SHA}}}
