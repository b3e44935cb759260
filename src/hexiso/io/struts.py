"""The ``[struts]`` section of a design file: the strut model of the six struts."""

from __future__ import annotations

from hexiso.core.struts import STRUT_MODELS, DStrut, Hysteretic, SpringDamper, StrutModel
from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader

__all__ = ["parse_strut_model"]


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
    try:
        result: StrutModel
        if model == "spring-damper":
            result = SpringDamper(r.raw("stiffness"), r.raw("damping", 0.0))
        elif model == "d-strut":
            result = DStrut(r.raw("k_a"), r.raw("k_b"), r.raw("c_a"))
        else:
            result = Hysteretic(r.raw("stiffness"), r.raw("loss_factor", 0.0))
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(f"{r.name}.{exc.field}", exc.value, exc.accepted) from None
    r.finish()
    return result
