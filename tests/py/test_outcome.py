"""Outcome classification (Table 1's classes) as a pure function, without PyBullet: contacts
and poses written by hand, the volumetric difference against the analytic overlap of two
boxes shifted along one side."""

import math

import numpy as np
import pytest

from gco.outcome import Contact, classify_outcome

TILE = np.array([0.6, 0.6, 0.015])
PLANE = 2.7  # grid plane height, m
TARGET = np.array([1.0, 2.0, PLANE + 0.0075, 0, 0, 0, 1.0])


def tilted(deg: float, z: float) -> np.ndarray:
    h = math.radians(deg) / 2
    return np.array([1.0, 2.0, z, math.sin(h), 0.0, 0.0, math.cos(h)])


def classify(contacts, final=TARGET):
    return classify_outcome(contacts, final, TARGET, TILE, PLANE)


def test_no_contact_and_seated_is_success_with_no_difference():
    out = classify([])
    assert out.status == "success" and out.success
    assert out.volumetric_difference == pytest.approx(0.0, abs=1e-12)
    # the paper's rule: largest side x smallest side x 5 mm
    assert out.threshold == pytest.approx(0.6 * 0.015 * 0.005)


@pytest.mark.parametrize("shift_mm, status", [(4.0, "success"), (6.0, "exceeded_threshold")])
def test_a_shifted_tile_is_measured_by_the_lost_overlap(shift_mm, status):
    final = TARGET.copy()
    final[0] += shift_mm / 1000
    out = classify([], final)
    # desired minus its overlap with a box shifted by d along x: d x side x thickness
    assert out.volumetric_difference == pytest.approx(shift_mm / 1000 * 0.6 * 0.015, rel=1e-9)
    assert out.status == status


def test_a_level_tile_meeting_the_grid_from_below_cannot_pass():
    c = Contact(1.0, 12, "main_tee_3_flange", "tile", 0.001, tilted(10.0, PLANE - 0.05))
    out = classify([c])
    assert out.status == "unable_to_pass"
    assert out.first_contact is c and "10 degrees" in out.message


@pytest.mark.parametrize("contact", [
    # tilted enough to fit: the contact is a collision
    Contact(1.0, 12, "cross_tee_2_web", "tile", 0.001, tilted(40.0, PLANE - 0.05)),
    # level, but from above the grid plane
    Contact(1.0, 12, "main_tee_3_web", "tile", 0.001, tilted(5.0, PLANE + 0.05)),
    # a robot link never "cannot fit the opening"
    Contact(1.0, 12, "main_tee_3_flange", "a6", 0.001, tilted(5.0, PLANE - 0.05)),
    # the slab and an obstacle are no grid
    Contact(1.0, 12, "slab", "tile", 0.001, tilted(5.0, PLANE - 0.05)),
    Contact(1.0, 12, "duct", "tile", 0.001, tilted(5.0, PLANE - 0.05)),
])
def test_other_contacts_are_collisions(contact):
    out = classify([contact])
    assert out.status == "collided"
    assert out.message == str(contact)


def test_the_first_contact_decides_and_contacts_beat_a_seated_tile():
    first = Contact(0.5, 3, "duct", "a5", 0.002, tilted(5.0, PLANE - 0.3))
    then = Contact(1.0, 12, "main_tee_3_flange", "tile", 0.001, tilted(5.0, PLANE - 0.05))
    out = classify([first, then])
    assert out.status == "collided" and out.first_contact is first
    assert len(out.contacts) == 2
    assert classify([then, first]).status == "unable_to_pass"


def test_any_contact_with_the_robot_itself_is_hit_robot_and_outranks_the_grid():
    grid = Contact(0.5, 100, "main_tee_2_web", "tile", 0.004, tilted(10, PLANE - 0.01))
    arm = Contact(0.9, 180, "link_3", "tile", 0.002, tilted(40, PLANE - 0.2), "robot")
    out = classify([grid, arm])
    assert out.status == "hit_robot"
    assert out.first_contact is arm and "link_3" in out.message
    wrist = Contact(0.1, 3, "link_2", "link_5", 0.003, TARGET, "self")
    assert classify([wrist]).status == "hit_robot"
    # without it the grid contact decides, as before
    assert classify([grid]).status == "unable_to_pass"
