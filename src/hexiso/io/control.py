"""The ``[control]`` section: active struts with the same feedback in each (docs/control.md).

    [struts]
    stiffness = 710.0                # N/m: actuator_stiffness + parallel_stiffness
    damping = 0.0                    # N s/m: the parallel damper

    [control]
    law = "iff"                      # "iff", "dvf" or "transfer"
    gain = "optimal"                 # rad/s (iff), N s/m (dvf), or "optimal"
    corner_hz = 0.0                  # iff: K(s) = g / (s + 2 pi corner_hz)
    parallel_stiffness = 71.0        # N/m (or actuator_stiffness; the other follows)
    parallel_fraction = 0.1          # or k_p / (k_a + k_p), without [struts]
    numerator = [10.0]               # transfer: K(s) = num / den, descending powers
    denominator = [1.0, 0.0]

The struts become :class:`hexiso.core.active.ActiveStrut`: ``[struts] stiffness`` is the
strut's passive stiffness ``k_a + k_p`` (a value that disagrees is refused), its
``damping`` the parallel damper. ``gain = "optimal"`` is the gain that maximises the
smallest damping ratio of the isolator modes with the file's ``[payload]``.

A file with ``[control]`` and no ``[struts]`` gives the loop alone, its split as
``parallel_fraction``: the study's hybrid design takes it (:func:`read_hybrid`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hexiso.core.active import CONTROL_LAWS, ActiveStrut
from hexiso.core.struts import SpringDamper, StrutModel
from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader

__all__ = ["CONTROL_KEYS", "read_control", "read_hybrid"]

CONTROL_KEYS = (
    "law",
    "gain",
    "corner_hz",
    "actuator_stiffness",
    "parallel_stiffness",
    "parallel_fraction",
    "numerator",
    "denominator",
)
#: The gain's bounds (rad/s for IFF, N s/m for DVF) and the corner's, with the reason.
_GAIN = (0.0, 1e9, "at most 1e9 (rad/s or N s/m)")
_CORNER = (0.0, 1e4, "at most 10 kHz")


def _stiffnesses(r: SectionReader, k: float | None) -> tuple[float, float]:
    """(k_a, k_p) from the section and the struts' stiffness ``k`` (None without
    ``[struts]``: ``parallel_fraction`` of a strut of 1 N/m)."""
    keys = ("actuator_stiffness", "parallel_stiffness", "parallel_fraction")
    given = [key for key in keys if r.has(key)]
    if k is None or (given and given[0] == "parallel_fraction"):
        if given != ["parallel_fraction"]:
            raise ConfigError(
                r.field(given[0] if given else "parallel_fraction"),
                r.table.get(given[0], "missing") if given else "missing",
                "parallel_fraction alone (k_p / (k_a + k_p), 0 to 1)"
                + ("" if k is not None else " without [struts]"),
            )  # fmt: skip
        alpha = r.number("parallel_fraction", minimum=0.0, maximum=0.99)
        stiffness = 1.0 if k is None else k
        return (1 - alpha) * stiffness, alpha * stiffness
    if "parallel_fraction" in given:
        raise ConfigError(
            r.field("parallel_fraction"), r.table["parallel_fraction"],
            "either parallel_fraction or the stiffnesses, not both",
        )  # fmt: skip
    values = {key: r.number(key, minimum=0.0, maximum=1e10, unit="N/m") for key in given}
    if not values:
        raise ConfigError(
            r.field("parallel_stiffness"), "missing",
            "parallel_stiffness, actuator_stiffness (N/m; the other is [struts] stiffness "
            "less it) or parallel_fraction",
        )  # fmt: skip
    k_a = values.get("actuator_stiffness", k - values.get("parallel_stiffness", 0.0))
    k_p = values.get("parallel_stiffness", k - k_a)
    if k_a <= 0 or k_p < 0 or not np.isclose(k_a + k_p, k, rtol=1e-9, atol=0):
        key = "actuator_stiffness" if "actuator_stiffness" in values else "parallel_stiffness"
        raise ConfigError(
            r.field(key), values[key],
            f"actuator_stiffness + parallel_stiffness = [struts] stiffness = {k:g} N/m, "
            "actuator_stiffness > 0",
        )  # fmt: skip
    return float(k_a), float(k_p)


def read_control(r: SectionReader, struts: StrutModel | None) -> tuple[ActiveStrut, bool]:
    """``[control]`` on the file's ``struts`` (spring-dampers with one value for the six;
    None: the loop alone, on struts of 1 N/m split by ``parallel_fraction``).

    Returns
    -------
    struts : ActiveStrut
        With the section's gain (0 when ``gain = "optimal"``: see the second value).
    optimal : bool
        Whether the gain is to be optimised (``gain = "optimal"``).

    Raises
    ------
    ConfigError
        Naming the key (``control.gain``), the value and what is accepted.
    """
    r = SectionReader(r.name, r.table, CONTROL_KEYS)
    if struts is not None and not isinstance(struts, SpringDamper):
        raise ConfigError("struts.model", struts.name, "spring-damper struts with [control]")
    k = np.ones(6) if struts is None else np.asarray(struts.k)
    c = np.zeros(6) if struts is None else np.asarray(struts.c)
    if np.ptp(k) > 0 or np.ptp(c) > 0:
        raise ConfigError(
            "struts.stiffness", list(k), "one value for the six struts with [control]"
        )
    law = r.string("law", "iff", choices=CONTROL_LAWS)
    raw: Any = r.raw("gain", 0.0 if law == "transfer" else ...)
    optimal = raw == "optimal"
    if optimal and law == "transfer":
        raise ConfigError(
            r.field("gain"), raw, "a number for the transfer law (its gain is in K(s))"
        )
    lo, hi, why = _GAIN
    gain = 0.0 if optimal else r.number("gain", minimum=lo, maximum=hi, why=why)
    corner = r.number("corner_hz", 0.0, minimum=_CORNER[0], maximum=_CORNER[1], unit="Hz",
                      why=_CORNER[2])  # fmt: skip
    k_a, k_p = _stiffnesses(r, None if struts is None else float(k[0]))
    num = r.raw("numerator", [1.0]) if law == "transfer" else [1.0]
    den = r.raw("denominator", [1.0]) if law == "transfer" else [1.0]
    r.finish()
    try:
        active = ActiveStrut(
            k_a, k_p, float(c[0]), law=law, gain=gain, corner_hz=corner,  # type: ignore[arg-type]
            numerator=tuple(num), denominator=tuple(den),
        )  # fmt: skip
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None
    except TypeError:
        raise ConfigError("control.numerator", num, "lists of numbers") from None
    return active, optimal


def read_hybrid(r: SectionReader, struts: StrutModel | None) -> tuple[ActiveStrut, bool]:
    """The loop of the hybrid design (the adopted isolator with ``[control]``'s loop,
    docs/control.md): :func:`read_control` on ``struts`` (None without ``[struts]``), the
    gain to be optimised unless the file gives the loop alone with a number.

    Returns
    -------
    loop : ActiveStrut
        Its law, corner, split ``alpha`` and parallel damper (to scale with
        :meth:`~hexiso.core.active.ActiveStrut.scaled_to`).
    optimal : bool
        Whether the hybrid's gain is the optimal one (iff and dvf).
    """
    loop, optimal = read_control(r, struts)
    return loop, optimal or (struts is not None and loop.law != "transfer")
