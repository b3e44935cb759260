"""Linear-elastic isotropic materials of the telescope model.

All values are SI: Young's modulus ``E`` in Pa, Poisson's ratio ``nu`` (dimensionless),
density ``rho`` in kg/m^3. Every entry carries its source.
"""

from __future__ import annotations

from dataclasses import dataclass

from hexiso.errors import InputError

__all__ = ["MATERIALS", "Material", "get_material", "lame_parameters"]


@dataclass(frozen=True)
class Material:
    """An isotropic linear-elastic material.

    Parameters
    ----------
    name : str
        Key of the material in :data:`MATERIALS` (or a user name).
    E : float
        Young's modulus, Pa.
    nu : float
        Poisson's ratio, dimensionless, in (-1, 0.5).
    rho : float
        Density, kg/m^3.
    source : str
        Where the values come from.
    """

    name: str
    E: float
    nu: float
    rho: float
    source: str = ""

    def __post_init__(self) -> None:
        if not self.E > 0.0:
            raise InputError(f"materials.{self.name}.E", self.E, "a Young's modulus > 0 Pa")
        if not -1.0 < self.nu < 0.5:
            raise InputError(f"materials.{self.name}.nu", self.nu, "a Poisson's ratio in (-1, 0.5)")
        if not self.rho > 0.0:
            raise InputError(f"materials.{self.name}.rho", self.rho, "a density > 0 kg/m^3")


def _cfrp_quasi_isotropic() -> tuple[float, float]:
    """E (Pa) and nu of a quasi-isotropic laminate from its ply properties (invariants).

    Ply: T300/5208 carbon/epoxy, E1 = 181 GPa, E2 = 10.3 GPa, G12 = 7.17 GPa,
    nu12 = 0.28 (Tsai and Hahn, *Introduction to Composite Materials*, 1980, Table 1.2).
    For a quasi-isotropic layup ([0/+45/-45/90]s) classical laminate theory gives
    E = (U1^2 - U4^2)/U1 and nu = U4/U1 with the Tsai-Pagano invariants U1, U4.
    """
    E1, E2, G12, nu12 = 181e9, 10.3e9, 7.17e9, 0.28
    nu21 = nu12 * E2 / E1
    d = 1.0 - nu12 * nu21
    Q11, Q22, Q12, Q66 = E1 / d, E2 / d, nu12 * E2 / d, G12
    U1 = (3 * Q11 + 3 * Q22 + 2 * Q12 + 4 * Q66) / 8
    U4 = (Q11 + Q22 + 6 * Q12 - 4 * Q66) / 8
    return (U1**2 - U4**2) / U1, U4 / U1


_E_CFRP, _NU_CFRP = _cfrp_quasi_isotropic()

#: The built-in material table, keyed by name.
MATERIALS: dict[str, Material] = {
    "zerodur": Material(
        "zerodur",
        E=90.3e9,
        nu=0.243,
        rho=2530.0,
        source="SCHOTT ZERODUR data sheet (E = 90.3 GPa, nu = 0.243, rho = 2.53 g/cm^3)",
    ),
    "ti6al4v": Material(
        "ti6al4v",
        E=113.8e9,
        nu=0.342,
        rho=4430.0,
        source="ASM Aerospace Specification Metals, Ti-6Al-4V (Grade 5), annealed",
    ),
    "invar36": Material(
        "invar36",
        E=141e9,
        nu=0.259,
        rho=8050.0,
        source="Carpenter Technology, Invar 36 alloy technical data sheet",
    ),
    "al6061": Material(
        "al6061",
        E=68.9e9,
        nu=0.33,
        rho=2700.0,
        source="ASM Aerospace Specification Metals, aluminium 6061-T6",
    ),
    "cfrp_qi": Material(
        "cfrp_qi",
        E=_E_CFRP,
        nu=_NU_CFRP,
        rho=1600.0,
        source=(
            "quasi-isotropic [0/+-45/90]s T300/5208 laminate by classical laminate theory "
            "from the ply data of Tsai and Hahn (1980), Table 1.2 (E = 69.7 GPa, nu = 0.30); "
            "rho = 1.6 g/cm^3 (same table)"
        ),
    ),
}


def get_material(name: str, field: str = "material") -> Material:
    """Look a material up by name.

    Parameters
    ----------
    name : str
        A key of :data:`MATERIALS` (case-insensitive; ``-``, ``_`` and spaces ignored).
    field : str
        The configuration field that named it, for the error message.

    Raises
    ------
    InputError
        If the name is not in the table.
    """
    key = name.lower().replace("-", "").replace(" ", "").replace("_", "")
    for k, m in MATERIALS.items():
        if k.replace("_", "") == key:
            return m
    raise InputError(field, name, f"one of {', '.join(sorted(MATERIALS))}")


def lame_parameters(material: Material) -> tuple[float, float]:
    """Lame parameters (lambda, mu) of a material, Pa."""
    E, nu = material.E, material.nu
    return E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
