"""The ``[disturbance]`` section and its files: wheel tables and measured spectra.

Parses a mapping such as::

    [[disturbance.wheels]]
    name = "RWA1"
    model = "ithaco-e"            # or table = "mywheel.toml" / "mywheel.csv" / { ... }
    position = [0.3, 0.0, 0.1]
    spin_axis = [0.0, 0.0, 1.0]   # or rotation = [[...], [...], [...]]

    [disturbance.pyramid]         # shorthand: four wheels (docs/disturbances.md, 1.3)
    model = "ithaco-e"
    cant_deg = 35.26
    radius = 0.3
    height = 0.1

    [disturbance.wheel_speed]
    rpm = [300.0, 3000.0]

    [[disturbance.cryocooler]]
    name = "cooler"
    drive_hz = 40.0
    harmonics = [1, 2, 3]
    axial_n = [0.2, 0.05, 0.02]
    position = [0.0, 0.5, 0.2]

    [[disturbance.measured]]
    file = "spectrum.csv"
    point = [0.0, 0.0, 0.0]
    kind = "acceleration"

into source objects of :mod:`hexiso.disturbance` (file formats: docs/disturbances.md,
section 5). Paths are relative to the design file's folder.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from hexiso.core.modal import DOF_NAMES
from hexiso.disturbance import (
    KINDS,
    LOCATIONS,
    WHEEL_KINDS,
    WHEEL_MODELS,
    WHEELS_NAME,
    Cryocooler,
    HarmonicSeries,
    MeasuredSpectrum,
    ReactionWheels,
    Source,
    Wheel,
    WheelTable,
    pyramid_wheels,
    rotation_from_axis,
)
from hexiso.disturbance.base import as_rotation
from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader, check_array, load_toml
from hexiso.io.sources import SourceNames

__all__ = [
    "CROSS_COLUMNS",
    "parse_disturbances",
    "read_measured_csv",
    "read_wheel_table",
    "wheel_table_from_mapping",
]

SECTION_KEYS = ("wheels", "pyramid", "wheel_speed", "cryocooler", "measured")
WHEEL_KEYS = ("name", "model", "table", "position", "spin_axis", "rotation")
PYRAMID_KEYS = ("model", "table", "cant_deg", "radius", "height", "center", "names")
CRYO_KEYS = (
    "name",
    "drive_hz",
    "harmonics",
    "axial_n",
    "lateral_n",
    "lateral_y_n",
    "axial_torque_nm",
    "lateral_torque_nm",
    "damping_ratio",
    "position",
    "axis",
    "rotation",
)
MEASURED_KEYS = ("name", "file", "point", "location", "kind")
#: The cross-spectrum columns of a measured CSV (upper triangle, DOF order).
CROSS_COLUMNS: tuple[str, ...] = tuple(
    f"{part}_{a}_{b}"
    for i, a in enumerate(DOF_NAMES)
    for b in DOF_NAMES[i + 1 :]
    for part in ("re", "im")
)


def _tables(r: SectionReader, key: str) -> list[Any]:
    value = r.raw(key, [])
    if isinstance(value, Mapping):
        return [value]
    if not isinstance(value, list):
        raise ConfigError(r.field(key), value, "an array of tables ([[" + r.field(key) + "]])")
    return value


def _config(exc: InputError, where: str) -> ConfigError:
    return ConfigError(exc.field, exc.value, f"{exc.accepted} (in {where})")


def _read_csv_rows(path: Path, key: str) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a CSV file (``#`` lines are comments)."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(key, str(path), "an existing CSV file (not found)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(key, str(path), f"a readable UTF-8 CSV file ({exc})") from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    rows = [[c.strip() for c in row] for row in csv.reader(lines)]
    if len(rows) < 2:
        raise ConfigError(key, str(path), "a header row and at least one data row")
    return [h.lower() for h in rows[0]], rows[1:]


def _numbers(rows: list[list[str]], ncol: int, path: Path, key: str) -> np.ndarray:
    for i, row in enumerate(rows):
        if len(row) != ncol:
            raise ConfigError(
                key, str(path), f"{ncol} columns in every row (row {i + 2}: {len(row)})"
            )
    try:
        data = np.array([[float(x) for x in row] for row in rows])
    except ValueError:
        raise ConfigError(key, str(path), "numbers in every row after the header") from None
    if not np.all(np.isfinite(data)):
        i, j = (int(v[0]) for v in np.nonzero(~np.isfinite(data)))
        raise ConfigError(key, str(path), f"finite numbers (row {i + 2}, column {j + 1} is not)")
    return data


def wheel_table_from_mapping(table: Any, key: str, name: str = "table") -> WheelTable:
    """A wheel table from a TOML mapping ``{radial_force = {harmonics, coefficients}, ...}``."""
    r = SectionReader(key, table, ("name", "source", *WHEEL_KINDS))
    series = {}
    for kind in WHEEL_KINDS:
        if not r.has(kind):
            series[kind] = HarmonicSeries(np.zeros(0), np.zeros(0), field=r.field(kind))
            continue
        s = r.table_of(kind, known=("harmonics", "coefficients", "phases_rad"))
        n = len(s.raw("harmonics")) if isinstance(s.raw("harmonics"), list) else -1
        if n < 0:
            raise ConfigError(s.field("harmonics"), s.raw("harmonics"), "a list of numbers")
        h = s.array("harmonics", (n,))
        c = s.array("coefficients", (n,), unit="N/rpm^2 or N m/rpm^2")
        p = s.array("phases_rad", (n,), np.zeros(n), unit="rad")
        try:
            series[kind] = HarmonicSeries(h, c, p, field=s.name)
        except InputError as exc:
            raise ConfigError(exc.field, exc.value, exc.accepted) from None
    if not any(s.harmonics.size for s in series.values()):
        raise ConfigError(key, table, "at least one of " + ", ".join(WHEEL_KINDS))
    return WheelTable(r.string("name", name), source=r.string("source", ""), **series)


def read_wheel_table(path: Path, key: str) -> WheelTable:
    """A wheel table from a file: TOML (as the mapping) or CSV ``kind,harmonic,coefficient``."""
    if path.suffix.lower() == ".toml":
        try:
            content = load_toml(path)
        except ConfigError as exc:
            raise ConfigError(key, str(path), exc.accepted) from None
        return wheel_table_from_mapping(content, f"{key}({path.name})", path.stem)
    if path.suffix.lower() != ".csv":
        raise ConfigError(key, str(path), "a .toml or .csv wheel table")
    header, rows = _read_csv_rows(path, key)
    if header != ["kind", "harmonic", "coefficient"]:
        raise ConfigError(key, str(path), "a header kind,harmonic,coefficient")
    parsed = []
    for i, row in enumerate(rows):
        if len(row) != 3:
            raise ConfigError(key, str(path), f"3 columns in every row (row {i + 2}: {len(row)})")
        try:
            parsed.append((row[0], float(row[1]), float(row[2])))
        except ValueError:
            raise ConfigError(
                key, str(path), f"numbers in the harmonic and coefficient columns (row {i + 2})"
            ) from None
    try:
        return WheelTable.from_rows(path.stem, parsed, field=f"{key}({path.name})")
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None


def _wheel_table(r: SectionReader, folder: Path) -> WheelTable:
    if r.has("model") == r.has("table"):
        raise ConfigError(
            r.field("model"),
            r.raw("model", None),
            "exactly one of model (" + ", ".join(WHEEL_MODELS) + ") or table (a file or a table)",
        )
    if r.has("model"):
        return WHEEL_MODELS[r.string("model", choices=tuple(WHEEL_MODELS))]
    table = r.raw("table")
    if isinstance(table, str):
        return read_wheel_table(folder / table, r.field("table"))
    return wheel_table_from_mapping(table, r.field("table"))


def _orientation(r: SectionReader, axis_key: str) -> np.ndarray:
    if r.has(axis_key) == r.has("rotation"):
        raise ConfigError(
            r.field(axis_key), r.raw(axis_key, None), f"exactly one of {axis_key} or rotation"
        )
    try:
        if r.has("rotation"):
            return as_rotation(r.array("rotation", (3, 3)), r.field("rotation"))
        return rotation_from_axis(r.array(axis_key, (3,)), r.field(axis_key))
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None


def _wheel(table: Any, key: str, folder: Path, index: int, names: SourceNames) -> Wheel:
    r = SectionReader(key, table, WHEEL_KEYS)
    name = names.claim(r.field("name"), r.raw("name", f"RWA{index + 1}"))
    wheel_table = _wheel_table(r, folder)
    position = r.array("position", (3,), unit="m")
    return Wheel(name, wheel_table, position, _orientation(r, "spin_axis"))


def _pyramid(table: Any, key: str, folder: Path, names: SourceNames) -> tuple[Wheel, ...]:
    r = SectionReader(key, table, PYRAMID_KEYS)
    wheel_table = _wheel_table(r, folder)
    cant = r.number("cant_deg", minimum=0.0, maximum=90.0, unit="deg")
    radius = r.number("radius", minimum=0.0, unit="m")
    height = r.number("height", 0.0, unit="m")
    center = r.array("center", (3,), [0.0, 0.0, 0.0], unit="m")
    given = r.raw("names", ["RWA1", "RWA2", "RWA3", "RWA4"])
    if not (isinstance(given, list) and len(given) == 4):
        raise ConfigError(r.field("names"), given, "4 wheel names")
    claimed = tuple(names.claim(f"{r.field('names')}[{i}]", n) for i, n in enumerate(given))
    return pyramid_wheels(wheel_table, cant, radius, height, center=center, names=claimed)


def _speed_range(r: SectionReader) -> tuple[float, float]:
    s = r.table_of("wheel_speed", known=("rpm",))
    lo, hi = s.array("rpm", (2,), unit="rpm")
    if not 0.0 <= lo < hi:
        raise ConfigError(s.field("rpm"), [lo, hi], "[rpm_min, rpm_max], 0 <= rpm_min < rpm_max")
    return float(lo), float(hi)


def _cryocooler(
    table: Any, key: str, reference: np.ndarray, index: int, names: SourceNames
) -> Cryocooler:
    r = SectionReader(key, table, CRYO_KEYS)
    name = names.claim(r.field("name"), r.raw("name", f"cryocooler{index + 1}"))
    drive = r.number("drive_hz", minimum=0.0, strict=True, unit="Hz")
    harmonics = r.raw("harmonics")
    if not (isinstance(harmonics, list) and harmonics):
        raise ConfigError(r.field("harmonics"), harmonics, "a list of harmonic numbers 1, 2, ...")
    n = len(harmonics)
    h = r.array("harmonics", (n,))
    amplitudes = np.zeros((n, 6))
    columns = {"lateral_n": [0], "lateral_y_n": [1], "axial_n": [2]}
    columns |= {"lateral_torque_nm": [3], "axial_torque_nm": [5]}
    if not any(r.has(k) for k in columns):
        raise ConfigError(key, table, "at least one of " + ", ".join(columns))
    for k, cols in columns.items():
        if r.has(k):
            amplitudes[:, cols[0]] = r.array(k, (n,), unit="N or N m")
    zeta = r.number("damping_ratio", 0.01, minimum=0.0, maximum=1.0, strict=True)
    position = r.array("position", (3,), unit="m")
    rotation = _orientation(r, "axis")
    try:
        return Cryocooler(
            name,
            drive,
            h,
            amplitudes,
            position,
            rotation,
            damping_ratio=zeta,
            reference_point=reference,
        )
    except InputError as exc:
        raise _config(exc, key) from None


def read_measured_csv(path: Path, key: str) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (K,) Hz and the CSD (K, 6, 6) of a measured-spectrum CSV file.

    Header ``frequency_hz`` then the six auto-spectra ``x, y, z, rx, ry, rz`` (7 columns),
    optionally followed by the 30 columns of :data:`CROSS_COLUMNS` (37 columns): the
    real and imaginary parts of S_jk for j before k; S_kj = conj(S_jk).
    """
    header, rows = _read_csv_rows(path, key)
    if len(header) not in (7, 37):
        raise ConfigError(
            key,
            str(path),
            f"7 or 37 columns (frequency_hz, 6 auto-spectra, 30 cross); got {len(header)}",
        )
    expected = {"frequency_hz", *DOF_NAMES} | (set(CROSS_COLUMNS) if len(header) == 37 else set())
    if header[0] != "frequency_hz" or set(header) != expected or len(set(header)) != len(header):
        raise ConfigError(
            key,
            str(path),
            "a header frequency_hz, x, y, z, rx, ry, rz[, re_x_y, im_x_y, ...] "
            f"(got {', '.join(header)})",
        )
    data = _numbers(rows, len(header), path, key)
    col = {h: data[:, i] for i, h in enumerate(header)}
    S = np.zeros((data.shape[0], 6, 6), dtype=complex)
    for j, a in enumerate(DOF_NAMES):
        S[:, j, j] = col[a]
        for k in range(j + 1, 6):
            b = DOF_NAMES[k]
            if f"re_{a}_{b}" in col:
                S[:, j, k] = col[f"re_{a}_{b}"] + 1j * col[f"im_{a}_{b}"]
                S[:, k, j] = np.conj(S[:, j, k])
    return col["frequency_hz"], S


def _measured(
    table: Any, key: str, folder: Path, index: int, names: SourceNames
) -> MeasuredSpectrum:
    r = SectionReader(key, table, MEASURED_KEYS)
    file = r.string("file")
    name = names.claim(r.field("name"), r.raw("name", Path(file).stem or f"measured{index + 1}"))
    path = folder / file
    f, S = read_measured_csv(path, r.field("file"))
    kind = r.string("kind", choices=KINDS)
    location = r.string("location", "base", choices=LOCATIONS)
    point = check_array(r.field("point"), r.raw("point"), (3,), unit="m")
    try:
        return MeasuredSpectrum(name, f, S, point, kind, location, source=str(path))
    except InputError as exc:
        raise _config(exc, r.field("file")) from None


def parse_disturbances(
    mapping: Any,
    folder: Path,
    *,
    reference_point: Any = (0.0, 0.0, 0.0),
    taken: Mapping[str, str] | None = None,
) -> tuple[Source, ...]:
    """The sources of a ``[disturbance]`` section.

    Parameters
    ----------
    mapping : mapping
        The section's content (the value of ``disturbance`` in the design file).
    folder : Path
        The design file's folder: file paths are relative to it.
    reference_point : (3,) array_like
        Where the wheels and cryocoolers give their wrench, m in the bus frame.
    taken : mapping of str to str, optional
        Source names already given, ``{name: what has it}`` (the ``[psd]`` source's).

    Returns
    -------
    tuple of Source
        One :class:`ReactionWheels` (every wheel and the pyramid), then the cryocoolers
        and the measured spectra, in file order.

    Raises
    ------
    ConfigError
        Naming the key (``disturbance.wheels[0].spin_axis``), the value and what is
        accepted. Every source name (of a wheel, a cryocooler, a measured spectrum) is
        one of its own: not one of
        :data:`hexiso.optics.budget.RESERVED_SOURCE_NAMES`, nor of ``taken``, nor
        ``"wheels"`` (the set of wheels, with wheels), nor another source's.
    """
    r = SectionReader("disturbance", mapping, SECTION_KEYS)
    ref = check_array("reference_point", reference_point, (3,), unit="m")
    folder = Path(folder)
    names = SourceNames(taken)
    listed = _tables(r, "wheels")
    if listed or r.has("pyramid"):
        names.holders.setdefault(WHEELS_NAME, "the set of wheels")
    wheels = [_wheel(t, f"disturbance.wheels[{i}]", folder, i, names) for i, t in enumerate(listed)]
    if r.has("pyramid"):
        wheels.extend(_pyramid(r.raw("pyramid"), "disturbance.pyramid", folder, names))
    sources: list[Source] = []
    if wheels:
        if not r.has("wheel_speed"):
            raise ConfigError("disturbance.wheel_speed", "missing", "rpm = [rpm_min, rpm_max]")
        try:
            sources.append(ReactionWheels(tuple(wheels), _speed_range(r), ref))
        except ConfigError:
            raise
        except InputError as exc:
            raise ConfigError("disturbance.wheels", exc.value, exc.accepted) from None
    elif r.has("wheel_speed"):
        raise ConfigError("disturbance.wheel_speed", r.raw("wheel_speed"), "wheels to spin")
    for i, t in enumerate(_tables(r, "cryocooler")):
        sources.append(_cryocooler(t, f"disturbance.cryocooler[{i}]", ref, i, names))
    for i, t in enumerate(_tables(r, "measured")):
        sources.append(_measured(t, f"disturbance.measured[{i}]", folder, i, names))
    return tuple(sources)
