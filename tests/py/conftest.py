"""Session fixtures (built once for the whole run, not per module).

Markers (pyproject.toml): ``slow`` (seconds to minutes each: physics of many cases,
subprocesses of the CLI, the examples) and ``gui`` (a real PyBullet GUI on Xvfb). ``make test``
runs everything, ``make test-fast`` runs ``-m "not slow and not gui"``.
"""

from __future__ import annotations

import pytest

import gco
from gco.demos import default_bundle, load_demonstrations
from gco.skill import learn
from gco.worksite import load_worksite


@pytest.fixture(scope="session")
def worksite():
    """The default worksite (assets/scenes/ceiling_t24.toml)."""
    return load_worksite()


@pytest.fixture(scope="session")
def robot(worksite):
    """Its robot (KDL), at the worksite's base pose. Tests must not change it."""
    return worksite.robot()


@pytest.fixture(scope="session")
def planner(worksite, robot):
    """A planner on the worksite's FCL scene (robot links and carried tile)."""
    return gco.Planner(robot, worksite.fcl_scene(robot))


@pytest.fixture(scope="session")
def raw_demos():
    """The bundled demonstrations, by demonstration cell."""
    return load_demonstrations(default_bundle())


@pytest.fixture(scope="session")
def skills(raw_demos):
    """One learnt skill per demonstration cell of the bundle."""
    return {cell: learn(d, cell) for cell, d in sorted(raw_demos.items())}
