"""The ``[struts]`` section of a design file: the strut model of the six struts."""

from __future__ import annotations

from typing import Any

from hexiso.core.struts import STRUT_MODELS, DStrut, Hysteretic, SpringDamper, StrutModel
from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader, check_number

__all__ = ["STRUT_BOUNDS", "STRUT_KEYS", "parse_strut_model"]

#: Stiffness range of one strut, N/m: from 1 mN/m (far softer than any suspension) to
#: 1e10 N/m (a steel bar of 1 m x 100 cm^2, a rigid mount); the ratio stays resolvable.
_K = (1e-3, 1e10, "from 1 mN/m to 1e10 N/m, a rigid steel mount")
#: Viscous damping of one strut, N s/m: up to 1e9 (beyond a hydraulic damper).
_C = (0.0, 1e9, "at most 1e9 N s/m, beyond any hydraulic damper")

#: Per key: (lowest, highest, reason) of every value (one number or a list of six).
STRUT_BOUNDS: dict[str, tuple[float, float, str]] = {
    "stiffness": _K,
    "damping": _C,
    "k_a": _K,
    "k_b": _K,
    "c_a": (1e-12, 1e9, "> 0 and at most 1e9 N s/m"),
    "loss_factor": (0.0, 10.0, "at most 10; measured elastomers stay below 2"),
}
#: The keys of each strut model (``model`` included).
STRUT_KEYS: dict[str, tuple[str, ...]] = {
    "spring-damper": ("model", "stiffness", "damping"),
    "d-strut": ("model", "k_a", "k_b", "c_a"),
    "hysteretic": ("model", "stiffness", "loss_factor"),
}
_UNITS = {"stiffness": "N/m", "damping": "N s/m", "k_a": "N/m", "k_b": "N/m", "c_a": "N s/m"}


def _bounded(r: SectionReader, key: str, default: Any = ...) -> Any:
    """The raw value of a strut parameter, each number within :data:`STRUT_BOUNDS`."""
    value = r.raw(key, default)
    lo, hi, why = STRUT_BOUNDS[key]
    items = value if isinstance(value, list) else [value]
    if isinstance(value, list) and len(value) != 6:
        raise ConfigError(r.field(key), value, "one number or a list of 6 (one per strut)")
    for x in items:
        u = _UNITS.get(key, "")
        check_number(r.field(key), x, minimum=lo, maximum=hi, strict=lo > 0, unit=u, why=why)
    return value


def _check_default_model(r: SectionReader) -> None:
    """Without ``model`` the struts are spring-dampers: keys of another model name it.

    A missing or misspelt ``model`` with the keys of a D-strut (or of a hysteretic
    strut) is reported as the missing ``struts.model``, not as an unknown ``k_a``.
    """
    keys = set(r.table) if isinstance(r.table, dict) else set()
    own = set(STRUT_KEYS["spring-damper"])
    for name, known in STRUT_KEYS.items():
        theirs = (keys & set(known)) - own
        if name != "spring-damper" and theirs:
            raise ConfigError(
                r.field("model"),
                "missing",
                f'model = "{name}" for the keys {", ".join(sorted(theirs))} '
                f"(without model the struts are spring-dampers: {', '.join(sorted(own))})",
            )


def parse_strut_model(r: SectionReader) -> StrutModel:
    """The ``[struts]`` section of a design file as a strut model.

    Keys by ``model`` (default ``"spring-damper"``); each parameter is one number or a
    list of six (one per strut):

    - ``spring-damper``: ``stiffness`` (N/m, > 0), ``damping`` (N s/m, >= 0, default 0);
    - ``d-strut``: ``k_a`` (N/m, > 0), ``k_b`` (N/m, > 0), ``c_a`` (N s/m, > 0);
    - ``hysteretic``: ``stiffness`` (N/m, > 0), ``loss_factor`` (>= 0, default 0).

    Parameters
    ----------
    r : SectionReader
        The reader of the ``[struts]`` table; unknown keys raise.

    Returns
    -------
    StrutModel

    Raises
    ------
    ConfigError
        Naming the key (``struts.k_b``), the value and what is accepted.
    """
    model = r.string("model", "spring-damper", choices=STRUT_MODELS)
    if not r.has("model"):
        _check_default_model(r)
    r = SectionReader(r.name, r.table, STRUT_KEYS[model])
    try:
        result: StrutModel
        if model == "spring-damper":
            result = SpringDamper(_bounded(r, "stiffness"), _bounded(r, "damping", 0.0))
        elif model == "d-strut":
            result = DStrut(_bounded(r, "k_a"), _bounded(r, "k_b"), _bounded(r, "c_a"))
        else:
            result = Hysteretic(_bounded(r, "stiffness"), _bounded(r, "loss_factor", 0.0))
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(f"{r.name}.{exc.field}", exc.value, exc.accepted) from None
    r.finish()
    return result
