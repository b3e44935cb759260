"""The files of a new user (imported by name: tests/ is on the path).

A user who brings everything of their own: a reduced telescope (the optical bench of
:mod:`superelement_models` written as a superelement file, with its own modal damping
of 1 %), their own reaction wheels (four listed wheels), a cryocooler, a 500 kg bus and
their own isolator in ``[hexapod]``/``[struts]`` (a 250 mm interface radius, struts of
k = 1200 N/m and c = 9.5 N s/m). Every function writes into a folder and returns the
paths; nothing here computes an expected value.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hexiso.io.superelement import write_superelement_file
from superelement_models import bench_reduced_model

#: The user's isolator, as their file gives it (m, deg, N/m, N s/m).
USER_HEXAPOD = {
    "payload_radius": 0.25,
    "base_radius": 0.30,
    "payload_pair_angle_deg": 20.0,
    "base_pair_angle_deg": 100.0,
    "height": 0.18,
}
USER_STRUTS = {"stiffness": 1200.0, "damping": 9.5}
#: The modal damping ratio of every fixed-interface mode of the user's telescope file.
USER_MODAL_DAMPING = 0.01
#: The user's bus: 500 kg, CoM 0.6 m below O_B (kg, m, kg m^2).
USER_BUS = {"mass": 500.0, "center_of_mass": [0.0, 0.0, -0.6], "inertia": [120.0, 110.0, 90.0]}

#: One cryocooler line (30 Hz, N) and the user's bus (tests/user_case.py), in TOML.
COOLER = """[jitter]
points = 200
[bus]
mass = 500.0
center_of_mass = [0.0, 0.0, -0.6]
inertia = [120.0, 110.0, 90.0]
[[disturbance.cryocooler]]
name = "cooler"
drive_hz = 30.0
harmonics = [1]
axial_n = [0.08]
lateral_n = [0.03]
damping_ratio = 0.01
position = [0.2, 0.1, -0.3]
axis = [0.0, 0.0, 1.0]
"""

_HEAD = """# A new user's budget: their telescope (--superelement), wheels, cryocooler, bus and
# their own isolator.
[jitter]
points = {points}

[budget]
speed_points = {speed_points}
"""

_WHEELS = """
[[disturbance.wheels]]
name = "W{i}"
model = "ithaco-e"
position = [{x:.4f}, {y:.4f}, -0.25]
spin_axis = [{ax:.6f}, {ay:.6f}, {az:.6f}]
"""

_REST = """
[disturbance.wheel_speed]
rpm = [600.0, 2400.0]

[[disturbance.cryocooler]]
name = "cooler"
drive_hz = 45.0
harmonics = [1, 2]
axial_n = [0.08, 0.02]
lateral_n = [0.01, 0.005]
damping_ratio = 0.01
position = [0.2, 0.1, -0.3]
axis = [0.0, 0.0, 1.0]
"""


def _table(name: str, values: dict[str, object]) -> str:
    lines = [f"[{name}]"]
    lines += [f"{k} = {v!r}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


def budget_text(
    *,
    hexapod: dict[str, float] | None = None,
    struts: dict[str, object] | None = None,
    bus: dict[str, object] | None = None,
    points: int = 150,
    speed_points: int = 9,
    extra: str = "",
) -> str:
    """The user's budget file as text (``hexapod=None`` and ``struts=None`` with
    ``hexapod={}``: no design in the file; ``extra``: lines appended)."""
    text = _HEAD.format(points=points, speed_points=speed_points)
    text += "\n" + _table("bus", USER_BUS if bus is None else bus)
    for i in range(4):
        a = np.deg2rad(45.0 + 90.0 * i)
        cant = np.deg2rad(35.26)
        axis = (np.cos(cant) * np.cos(a), np.cos(cant) * np.sin(a), np.sin(cant))
        text += _WHEELS.format(
            i=i + 1,
            x=0.35 * np.cos(a),
            y=0.35 * np.sin(a),
            ax=axis[0],
            ay=axis[1],
            az=axis[2],
        )
    text += _REST
    hexapod = USER_HEXAPOD if hexapod is None else hexapod
    if hexapod:
        text += "\n" + _table("hexapod", hexapod)
        text += "\n" + _table("struts", USER_STRUTS if struts is None else struts)
    return text + extra


@dataclass(frozen=True)
class UserCase:
    """The paths of the new user's files."""

    budget: Path  # the design file: [jitter], [budget], [bus], [disturbance], [hexapod], [struts]
    superelement: Path  # the reduced telescope (superelement file)

    def argv(self, command: str = "budget", *more: str) -> list[str]:
        """The command line ``hexiso COMMAND budget.toml --superelement telescope.h5``."""
        return [command, str(self.budget), "--superelement", str(self.superelement), *more]


def write_telescope(folder: Path) -> Path:
    """The user's reduced telescope as a superelement file (modal damping 1 %)."""
    model = bench_reduced_model(modal_damping=np.full(12, USER_MODAL_DAMPING))
    return write_superelement_file(folder / "telescope.h5", model)


def write_user_case(folder: Path, name: str = "budget.toml", **kwargs: object) -> UserCase:
    """Write the user's telescope and budget file into ``folder`` (``kwargs``: of
    :func:`budget_text`); the telescope is written once and shared."""
    folder.mkdir(parents=True, exist_ok=True)
    se = folder / "telescope.h5"
    if not se.exists():
        write_telescope(folder)
    path = folder / name
    path.write_text(budget_text(**kwargs))  # type: ignore[arg-type]
    return UserCase(path, se)


@dataclass(frozen=True)
class CoolerCase:
    """The user's telescope on some isolators under :data:`COOLER` (one cryocooler line
    and the user's bus): the superelement file's model, the jitter analysis and the
    budget's inputs."""

    imported: Any
    analysis: Any
    inputs: Any
    hexapod: Any


def cooler_case(folder: Path, isolators: Mapping[str, Any] | None = None) -> CoolerCase:
    """:class:`CoolerCase` of ``isolators`` (default: the user's own isolator as
    ``"design"``), written into ``folder``."""
    from hexiso.core.geometry import Hexapod
    from hexiso.io.document import DesignDocument
    from hexiso.io.superelement import read_superelement_file
    from hexiso.isolator.model import Isolator
    from hexiso.optics.imported import analysis_from_imported

    imported = read_superelement_file(write_telescope(folder))
    (folder / "cooler.toml").write_text(COOLER)
    doc = DesignDocument.load(folder / "cooler.toml")
    settings = doc.jitter_settings()
    hexapod = Hexapod.symmetric(**USER_HEXAPOD)
    if isolators is None:
        own = Isolator.spring_damper(hexapod, USER_STRUTS["stiffness"], USER_STRUTS["damping"])
        isolators = {"design": own}
    analysis = analysis_from_imported(imported, dict(isolators), settings)
    return CoolerCase(imported, analysis, doc.budget_inputs(settings), hexapod)
