"""Property test over the bound API (hypothesis, a few seconds): every adversarial input gets a
clean ValueError, or a finite result that agrees with an independent oracle (PyBullet FK,
scipy's quaternion mean, brute-force DTW, Monte Carlo volumes). bench/fuzz.py runs the same
cases for longer, each batch in its own process so that a crash or a hang is counted."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzkit import CASES, Context, Source, classify


@pytest.fixture(scope="module")
def ctx():
    return Context()


@pytest.mark.parametrize("name", sorted(CASES))
@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_bad_input_is_a_clean_error_and_good_input_agrees_with_an_oracle(ctx, name, data):
    outcome, detail = classify(ctx, name, Source.from_hypothesis(data))
    assert outcome in ("ok", "clean"), f"{outcome}: {detail}"
