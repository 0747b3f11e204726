"""Demonstrations from recorders (gco import-demos): bags written by rosbags' own writer in both
storage formats (PoseStamped, and /tf with a static transform in the chain), a Motive-style CSV
made here (centimetres, y up), a calibration; each imports to the bundled demonstrations' tcp
poses, which the truth here is. Bad input: one line, exit 2."""

import numpy as np
import pytest

from gco import _pose as P
from gco.cli import main
from gco.demos import default_bundle, load_demonstrations

CELL = (3, 5)


@pytest.fixture(scope="module")
def truth():
    return load_demonstrations(default_bundle())[CELL][:2]


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def _pose_msg(T, stamp, frame, p, q):
    Header, Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
    ns = int(round(stamp * 1e9))
    return Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame), \
        T["geometry_msgs/msg/Point"](x=p[0], y=p[1], z=p[2]), \
        T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3])


def _world_in_tracker():
    """The calibration's inverse: poses are written in a tracker frame turned and moved."""
    cal = np.concatenate([[1.5, -0.4, 0.2], P.quat_axis_angle((0, 0, 1), 0.6)])
    return cal, P.inverse(cal)


def write_pose_bag(path, demos, storage, tracker_from_world, offset=100.0):
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts, T = _typestore(), _typestore().types
    with Writer(path, version=8, storage_plugin=storage) as w:
        conn = w.add_connection("/tool/pose", "geometry_msgs/msg/PoseStamped", typestore=ts)
        t0 = offset
        for d in demos:
            for t, p, q in zip(d.time, d.positions, d.orientations):
                pose = P.compose(tracker_from_world, np.concatenate([p, q]))
                h, pt, qt = _pose_msg(T, t0 + t, "tracker", pose[:3], pose[3:])
                msg = T["geometry_msgs/msg/PoseStamped"](header=h, pose=T["geometry_msgs/msg/Pose"](
                    position=pt, orientation=qt))
                w.write(conn, int((t0 + t) * 1e9), ts.serialize_cdr(msg, conn.msgtype))
            t0 += float(d.time[-1]) + 5.0  # a gap between demonstrations


@pytest.mark.parametrize("storage", ["SQLITE3", "MCAP"])
def test_a_posestamped_bag_with_a_calibration_imports_to_the_tcp_poses(tmp_path, truth, storage):
    from rosbags.rosbag2 import StoragePlugin

    cal, inv = _world_in_tracker()
    write_pose_bag(tmp_path / "bag", truth, getattr(StoragePlugin, storage), inv)
    (tmp_path / "cal.yaml").write_text(f"translation: {cal[:3].tolist()}\nrotation: {cal[3:].tolist()}\n")
    out = tmp_path / "demos"
    assert main(["import-demos", str(tmp_path / "bag"), "--cell", "3,5", "--out", str(out),
                 "--topic", "/tool/pose", "--calibration", str(tmp_path / "cal.yaml")]) == 0
    got = load_demonstrations(out)[CELL]
    assert len(got) == len(truth)  # split at the gaps
    for g, t in zip(got, truth):
        np.testing.assert_allclose(g.time, t.time - t.time[0], atol=2e-9)
        np.testing.assert_allclose(g.positions, t.positions, atol=1e-9)
        dq = np.minimum(np.abs(np.asarray(g.orientations) - t.orientations).max(1),
                        np.abs(np.asarray(g.orientations) + t.orientations).max(1))
        assert dq.max() < 1e-9


def test_a_tf_frame_through_a_static_transform(tmp_path, truth):
    """world -> tracker (static) -> tool (dynamic): the chain resolved to the tool's poses."""
    from rosbags.rosbag2 import Writer

    cal, inv = _world_in_tracker()
    ts = _typestore()
    T = ts.types

    def tf(stamp, parent, child, pose):
        h, p, q = _pose_msg(T, stamp, parent, pose[:3], pose[3:])
        tr = T["geometry_msgs/msg/Transform"](translation=T["geometry_msgs/msg/Vector3"](
            x=p.x, y=p.y, z=p.z), rotation=q)
        return T["tf2_msgs/msg/TFMessage"](transforms=[T["geometry_msgs/msg/TransformStamped"](
            header=h, child_frame_id=child, transform=tr)])

    d = truth[0]
    with Writer(tmp_path / "tfbag", version=8) as w:
        static = w.add_connection("/tf_static", "tf2_msgs/msg/TFMessage", typestore=ts)
        dyn = w.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=ts)
        w.write(static, 1, ts.serialize_cdr(tf(0.0, "world", "tracker", cal), static.msgtype))
        for t, p, q in zip(d.time, d.positions, d.orientations):
            pose = P.compose(inv, np.concatenate([p, q]))
            w.write(dyn, int((10 + t) * 1e9), ts.serialize_cdr(tf(10 + t, "tracker", "tool", pose),
                                                               dyn.msgtype))
    out = tmp_path / "demos"
    assert main(["import-demos", str(tmp_path / "tfbag"), "--cell", "3,5", "--out", str(out),
                 "--frame", "tool"]) == 0
    (g,) = load_demonstrations(out)[CELL]
    np.testing.assert_allclose(g.positions, d.positions, atol=1e-9)


def test_a_motive_csv_in_centimetres_y_up(tmp_path, truth):
    d = truth[0]
    # world (z up) to Motive's frame (y up): x stays, y_motive = z, z_motive = -y
    r = P.quat_axis_angle((1, 0, 0), -np.pi / 2)
    rows = []
    for k, (t, p, q) in enumerate(zip(d.time, d.positions, d.orientations)):
        pose = P.compose(np.concatenate([[0, 0, 0], r]), np.concatenate([p, q]))
        cells = [f"{v:.12g}" for v in [*pose[3:], *(100 * pose[:3])]]
        if k == 5:
            cells = [""] * 7  # an occluded frame
        rows.append(",".join([str(k), f"{t:.9f}", *cells, "0.0001"]))
    head = ("Format Version,1.23,Take Name,tile,Capture Frame Rate,50,Rotation Type,Quaternion,"
            "Length Units,Centimeters,Coordinate Space,Global")
    text = "\n".join([head, "", ",Type," + ",".join(["Rigid Body"] * 8),
                      ",Name," + ",".join(["tool"] * 8), ",ID," + ",".join(["1"] * 8),
                      ",," + ",".join(["Rotation"] * 4 + ["Position"] * 3 + ["Mean Marker Error"]),
                      "Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,", *rows]) + "\n"
    (tmp_path / "take.csv").write_text(text)
    out = tmp_path / "demos"
    assert main(["import-demos", str(tmp_path / "take.csv"), "--cell", "3,5", "--out", str(out),
                 "--body", "tool"]) == 0
    (g,) = load_demonstrations(out)[CELL]
    keep = np.arange(len(d.time)) != 5
    np.testing.assert_allclose(g.positions, d.positions[keep], atol=1e-9)


def test_bad_input_is_one_line_and_exit_2(tmp_path, truth, capsys):
    from rosbags.rosbag2 import StoragePlugin

    write_pose_bag(tmp_path / "bag", truth[:1], StoragePlugin.SQLITE3, P.inverse(_world_in_tracker()[0]))
    out = str(tmp_path / "demos")
    for args, word in ((["--topic", "/nope"], "no topic '/nope'"),
                       (["--frame", "tool"], "no /tf"),
                       ([], "one of --topic"),
                       (["--topic", "/tool/pose", "--calibration", str(tmp_path / "missing.yaml")],
                        "no such file")):
        assert main(["import-demos", str(tmp_path / "bag"), "--cell", "3,5", "--out", out, *args]) == 2
        err = capsys.readouterr().err
        assert word in err and len(err.strip().splitlines()) == 1, err
    (tmp_path / "x.csv").write_text("not motive\n")
    assert main(["import-demos", str(tmp_path / "x.csv"), "--cell", "3,5", "--out", out,
                 "--body", "tool"]) == 2
    assert "not a Motive CSV" in capsys.readouterr().err


def test_a_topic_that_is_no_pose_a_frame_without_chain_and_an_empty_topic(tmp_path, capsys):
    from rosbags.rosbag2 import Writer

    ts = _typestore()
    T = ts.types
    with Writer(tmp_path / "bag", version=8) as w:
        text = w.add_connection("/note", "std_msgs/msg/String", typestore=ts)
        w.add_connection("/tool/pose", "geometry_msgs/msg/PoseStamped", typestore=ts)  # empty
        tf = w.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=ts)
        w.write(text, 1, ts.serialize_cdr(T["std_msgs/msg/String"](data="hello"), text.msgtype))
        h, p, q = _pose_msg(T, 1.0, "world", [0, 0, 1], [0, 0, 0, 1])
        msg = T["tf2_msgs/msg/TFMessage"](transforms=[T["geometry_msgs/msg/TransformStamped"](
            header=h, child_frame_id="camera", transform=T["geometry_msgs/msg/Transform"](
                translation=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=1.0), rotation=q))])
        w.write(tf, 2, ts.serialize_cdr(msg, tf.msgtype))
    out = str(tmp_path / "demos")
    for args, word in ((["--topic", "/note"], "carries std_msgs/msg/String, not"),
                       (["--frame", "tool"], "frame 'tool' has no chain"),
                       (["--topic", "/tool/pose"], "no message on /tool/pose")):
        assert main(["import-demos", str(tmp_path / "bag"), "--cell", "3,5", "--out", out, *args]) == 2
        err = capsys.readouterr().err
        assert word in err and len(err.strip().splitlines()) == 1, err
