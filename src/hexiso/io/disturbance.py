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
section 5). Paths are relative to the design file's folder. Every name and number is
checked at reading against :mod:`hexiso.io.sources` (a name of its own, physical bounds).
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
from hexiso.io.config import MAX_LENGTH_M
from hexiso.io.reader import FREQUENCY_RANGE_HZ, SectionReader, check_array, load_toml
from hexiso.io.sources import (
    DAMPING_RATIO_RANGE,
    MAX_FORCE_N,
    MAX_HARMONIC,
    MAX_TORQUE_NM,
    MAX_WHEEL_RPM,
    WHY_AMPLITUDE,
    WHY_FREQUENCY,
    WHY_HARMONIC,
    WHY_LENGTH,
    WHY_RPM,
    WHY_ZETA,
    SourceNames,
    check_measured_values,
    check_wheel_series,
    read_bounded,
    read_direction,
    read_point,
)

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
            series[kind] = check_wheel_series(HarmonicSeries(h, c, p, field=s.name), s.name)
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
    field = f"{key}({path.name})"
    try:
        table = WheelTable.from_rows(path.stem, parsed, field=field)
        for kind in WHEEL_KINDS:
            check_wheel_series(table.series(kind), f"{field}.{kind}")
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None
    return table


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
        return rotation_from_axis(read_direction(r, axis_key), r.field(axis_key))
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None


def _wheel(table: Any, key: str, folder: Path, index: int, names: SourceNames) -> Wheel:
    r = SectionReader(key, table, WHEEL_KEYS)
    name = names.claim(r.field("name"), r.raw("name", f"RWA{index + 1}"))
    wheel_table = _wheel_table(r, folder)
    position = read_point(r, "position")
    return Wheel(name, wheel_table, position, _orientation(r, "spin_axis"))


def _pyramid(table: Any, key: str, folder: Path, names: SourceNames) -> tuple[Wheel, ...]:
    r = SectionReader(key, table, PYRAMID_KEYS)
    wheel_table = _wheel_table(r, folder)
    why = "the elevation of the spin axes above the bus x-y plane"
    cant = r.number("cant_deg", minimum=0.0, maximum=90.0, unit="deg", why=why)
    lim = MAX_LENGTH_M
    radius = r.number("radius", minimum=0.0, maximum=lim, unit="m", why=WHY_LENGTH)
    height = r.number("height", 0.0, minimum=-lim, maximum=lim, unit="m", why=WHY_LENGTH)
    center = read_point(r, "center", [0.0, 0.0, 0.0])
    given = r.raw("names", ["RWA1", "RWA2", "RWA3", "RWA4"])
    if not (isinstance(given, list) and len(given) == 4):
        raise ConfigError(r.field("names"), given, "4 wheel names")
    claimed = tuple(names.claim(f"{r.field('names')}[{i}]", n) for i, n in enumerate(given))
    return pyramid_wheels(wheel_table, cant, radius, height, center=center, names=claimed)


def _independent(r: SectionReader) -> bool:
    """``[disturbance.wheel_speed] independent``: each wheel at its own speed."""
    return r.table_of("wheel_speed", known=("rpm", "independent")).boolean("independent", False)


def _speed_range(r: SectionReader) -> tuple[float, float]:
    s = r.table_of("wheel_speed", known=("rpm", "independent"))
    lo, hi = s.array("rpm", (2,), unit="rpm")
    if not 0.0 <= lo < hi <= MAX_WHEEL_RPM:
        raise ConfigError(
            s.field("rpm"),
            s.raw("rpm"),
            f"[rpm_min, rpm_max], 0 <= rpm_min < rpm_max <= {MAX_WHEEL_RPM:g} rpm ({WHY_RPM})",
        )
    return float(lo), float(hi)


def _harmonic_numbers(r: SectionReader, drive_hz: float) -> np.ndarray:
    """``harmonics`` of a cryocooler: integers from 1 to :data:`MAX_HARMONIC`, ascending,
    their lines ``h drive_hz`` at most the highest frequency analysed."""
    harmonics = r.raw("harmonics")
    top = FREQUENCY_RANGE_HZ[1]
    accepted = (
        f"a list of harmonic numbers 1, 2, ..., strictly ascending, at most {MAX_HARMONIC} "
        f"({WHY_HARMONIC}) and at most {top:g} Hz / drive_hz (the highest frequency analysed)"
    )
    if not (isinstance(harmonics, list) and harmonics):
        raise ConfigError(r.field("harmonics"), harmonics, accepted)
    h = r.array("harmonics", (len(harmonics),))
    bad = np.any(h < 1) or np.any(h > MAX_HARMONIC) or np.any(h != np.round(h))
    if bad or np.any(np.diff(h) <= 0) or h[-1] * drive_hz > top:
        raise ConfigError(r.field("harmonics"), harmonics, accepted)
    return h


#: The amplitude keys of a cryocooler: the component of the cooler frame each gives, and
#: its largest value.
_AMPLITUDES = {
    "lateral_n": (0, MAX_FORCE_N, "N"),
    "lateral_y_n": (1, MAX_FORCE_N, "N"),
    "axial_n": (2, MAX_FORCE_N, "N"),
    "lateral_torque_nm": (3, MAX_TORQUE_NM, "N m"),
    "axial_torque_nm": (5, MAX_TORQUE_NM, "N m"),
}


def _cryocooler(
    table: Any, key: str, reference: np.ndarray, index: int, names: SourceNames
) -> Cryocooler:
    r = SectionReader(key, table, CRYO_KEYS)
    name = names.claim(r.field("name"), r.raw("name", f"cryocooler{index + 1}"))
    lo, hi = FREQUENCY_RANGE_HZ
    kw: dict[str, Any] = {"minimum": lo, "maximum": hi, "strict": True, "why": WHY_FREQUENCY}
    drive = r.number("drive_hz", unit="Hz", **kw)
    h = _harmonic_numbers(r, drive)
    n = h.size
    amplitudes = np.zeros((n, 6))
    if not any(r.has(k) for k in _AMPLITUDES):
        raise ConfigError(key, table, "at least one of " + ", ".join(_AMPLITUDES))
    for k, (col, top, unit) in _AMPLITUDES.items():
        if r.has(k):
            amplitudes[:, col] = read_bounded(r, k, n, 0.0, top, unit, WHY_AMPLITUDE)
    zlo, zhi = DAMPING_RATIO_RANGE
    zeta = r.number("damping_ratio", 0.01, minimum=zlo, maximum=zhi, why=WHY_ZETA)
    position = read_point(r, "position")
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


def read_measured_csv(path: Path, key: str, kind: str = "wrench") -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (K,) Hz and the CSD (K, 6, 6) of a measured-spectrum CSV file.

    Header ``frequency_hz`` then the six auto-spectra ``x, y, z, rx, ry, rz`` (7 columns),
    optionally followed by the 30 columns of :data:`CROSS_COLUMNS` (37 columns): the
    real and imaginary parts of S_jk for j before k; S_kj = conj(S_jk). The frequencies
    must lie within :data:`hexiso.io.reader.FREQUENCY_RANGE_HZ`, every value within
    +-:data:`MAX_MEASURED_VALUE` of ``kind`` (a :class:`ConfigError` naming ``key``, the
    row and the column otherwise).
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
    check_measured_values(data, header, path, key, kind)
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
    kind = r.string("kind", choices=KINDS)
    path = folder / file
    f, S = read_measured_csv(path, r.field("file"), kind)
    location = r.string("location", "base", choices=LOCATIONS)
    point = read_point(r, "point")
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
            sources.append(
                ReactionWheels(
                    tuple(wheels), _speed_range(r), ref, independent_speeds=_independent(r)
                )
            )
        except ConfigError:
            raise
        except InputError as exc:
            raise ConfigError("disturbance.wheels", exc.value, exc.accepted) from None
    elif r.has("wheel_speed"):
        raise ConfigError(
            "disturbance.wheel_speed",
            r.raw("wheel_speed"),
            "wheels to spin: a [disturbance.pyramid] or [[disturbance.wheels]]",
        )
    for i, t in enumerate(_tables(r, "cryocooler")):
        sources.append(_cryocooler(t, f"disturbance.cryocooler[{i}]", ref, i, names))
    for i, t in enumerate(_tables(r, "measured")):
        sources.append(_measured(t, f"disturbance.measured[{i}]", folder, i, names))
    return tuple(sources)
