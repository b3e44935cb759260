"""The verdict of a value against an upper-bound requirement, in words."""

from __future__ import annotations

import math
import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from hexiso.errors import InputError
from hexiso.optics.jitter import DEFAULT_REQUIREMENT_ARCSEC, RandomJitter
from hexiso.optics.requirement import format_ratio, requirement_verdict

REQ = DEFAULT_REQUIREMENT_ARCSEC  # 0.007 arcsec: the requirement the note quotes


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (0.002, "meets with margin 3.5x"),  # 0.007 / 0.002 = 3.5
        (REQ, "meets with margin 1x"),  # equal meets (RandomJitter.meets: <=)
        (0.0, "meets with margin infinite"),  # 0.007 / 0
        (7e-6, "meets with margin 1,000x"),  # 0.007 / 7e-6 = 1000
        (0.014, "fails by 2x"),  # 0.014 / 0.007 = 2
        (0.07, "fails by 10x"),  # 0.07 / 0.007 = 10
        (0.0071, "fails by 1.01x"),  # 0.0071 / 0.007 = 1.0143
        (7.0, "fails by 1,000x"),  # 7 / 0.007 = 1000
    ],
)
def test_verdict_phrase(value: float, expected: str) -> None:
    assert requirement_verdict(value, REQ) == expected


def test_format_ratio() -> None:
    assert format_ratio(3.14159) == "3.14x"
    assert format_ratio(99.4) == "99.4x"
    assert format_ratio(123456.0) == "123,456x"
    assert format_ratio(1.234e8) == "1.23e+08x"
    assert format_ratio(math.inf) == "infinite"


@pytest.mark.parametrize(
    ("value", "requirement", "field"),
    [
        (-1e-3, REQ, "value"),
        (math.nan, REQ, "value"),
        (math.inf, REQ, "value"),
        (1e-3, 0.0, "requirement"),
        (1e-3, -REQ, "requirement"),
        (1e-3, math.nan, "requirement"),
    ],
)
def test_bad_input(value: float, requirement: float, field: str) -> None:
    with pytest.raises(InputError) as err:
        requirement_verdict(value, requirement)
    assert err.value.field == field


@given(
    value=st.floats(min_value=0.0, max_value=1e3, allow_nan=False),
    requirement=st.floats(min_value=1e-6, max_value=1e3, allow_nan=False),
)
def test_verdict_agrees_with_the_analysis_and_states_the_ratio(
    value: float, requirement: float
) -> None:
    text = requirement_verdict(value, requirement)
    rj = RandomJitter(None, {}, {}, {"c": value}, requirement)  # type: ignore[arg-type]
    assert text.startswith("meets with margin " if rj.meets("c") else "fails by ")
    ratio = requirement / value if value > 0 else math.inf
    ratio = ratio if rj.meets("c") else value / requirement
    if math.isinf(ratio):  # a zero value (or one whose ratio overflows)
        assert text.endswith("infinite")
        return
    m = re.search(r"([\d,.e+]+)x$", text)
    assert m is not None, text
    assert float(m.group(1).replace(",", "")) == pytest.approx(ratio, rel=5e-3)
