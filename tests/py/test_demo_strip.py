"""gco generate-demos --strip shows the demonstration it has just verified: its verified joint
path, not IK on the recording, whose tracker noise makes another motion (one that collided,
under the label of a demonstration that had passed)."""

import numpy as np
import pytest

from gco.cli import main


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


@pytest.mark.slow
def test_strip_of_a_verified_demonstration_says_success(tmp_path, capsys):
    strip = tmp_path / "strip.png"
    # seed 0, cell (1, 3), typical human: IK on the recorded poses collided here
    assert main(["generate-demos", "--cells", "1,3", "--per-cell", "1", "--out", str(tmp_path / "d"),
                 "--strip", str(strip)]) == 0
    out = capsys.readouterr().out
    assert f"strip of the first demonstration (success) written to {strip}" in out, out
    assert _png_size(strip) == (6 * 320 + 5 * 4, 240)  # six 320 x 240 frames, 4 px apart


@pytest.mark.slow
def test_verified_joint_path_is_the_recorded_motion_and_seats_the_tile(worksite, robot, tmp_path):
    from gco.expert import generate_demos
    from gco.sim import render_execution

    verified: list = []
    demos, cells, _ = generate_demos(worksite, 1, cells=[(5, 3)], per_cell=2, log=lambda *_: None,
                                     human="typical", verified=verified)
    assert len(verified) == len(demos) == 2
    for q, d in zip(verified, demos):
        q = np.asarray(q)
        assert q.shape == (len(d.time), robot.dof)
        # the recording is this motion plus the tracker's noise (millimetres), nothing else
        tcp = np.array([robot.forward_kinematics(row)[:3] for row in q])
        off = np.linalg.norm(tcp - np.asarray(d.positions), axis=1)
        assert np.median(off) < 2e-3 and off.max() < 1e-2, (np.median(off), off.max())
    out = render_execution(worksite, np.asarray(verified[0]), cells[0], tmp_path / "s.png",
                           frames=3, robot=robot)
    assert out.success, out.message
