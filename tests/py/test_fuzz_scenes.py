"""Scene files beyond the property test (tests/py/test_fuzz.py runs fuzz_scenes.py's cases with
the others: a clean one-line ValueError naming the file, or the values its TOML text says):
``gco check-scene`` on a spoilt scene exits 0, 1 or 2 with at most one line on stderr, and the
judge itself is not vacuous. bench/fuzz.py runs every case for longer."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzz_scenes import check_scene_cli
from fuzzkit import Source, Wrong

@pytest.mark.slow
@settings(max_examples=6, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_check_scene_on_a_spoilt_scene_exits_0_1_or_2_with_one_line(data):
    try:
        check_scene_cli(Source.from_hypothesis(data))
    except Wrong as exc:
        pytest.fail(str(exc))


def test_the_judge_is_not_vacuous(tmp_path):
    """The judge refuses what it should: a message without the file, a second line, a value
    that differs from the file's."""
    from fuzz_scenes import judge

    from gco.worksite import DEFAULT_SCENE

    text = DEFAULT_SCENE.read_text().replace('"../urdf/', f'"{DEFAULT_SCENE.parent.parent}/urdf/')
    path = tmp_path / "scene.toml"
    path.write_text(text)
    assert judge(path, text) == "ok"
    # the file says one thing, the judge is told it said another
    with pytest.raises(Wrong, match="plane_height"):
        judge(path, text.replace("plane_height = 2.80", "plane_height = 2.81"))
    bad = text.replace("plane_height = 2.80", "plane_height = true")
    path.write_text(bad)
    assert judge(path, bad) == "clean"
