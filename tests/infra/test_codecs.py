"""The array codec (``hexiso.infra.arrays``) and each cached type's ``to_arrays`` /
``from_arrays``: a value read back is the value written, field for field and bit for bit.

The comparison (:func:`assert_same`) walks every dataclass field on its own, without the
codec, so that a field the codec drops or changes fails here, where it is added.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import pytest
import scipy.sparse as sp

from hexiso.design.optset import OptimalSet
from hexiso.design.solver import SearchOutcome
from hexiso.infra.arrays import CodecError, nest, pack, part, unpack
from hexiso.structure.superelement import Superelement
from hexiso.telescope.fem import Assembly
from hexiso.telescope.geometry import TelescopeMesh
from hexiso.telescope.model import Modes, TelescopeModel


def assert_same(a: object, b: object, where: str = "value") -> None:
    """``a`` and ``b`` hold the same content: same types, arrays bit for bit (dtype and
    shape included), sparse matrices by their CSR arrays, mappings and tuples item by
    item, dataclasses field by field (``compare=False`` fields too, but the basis)."""
    assert type(a) is type(b), f"{where}: {type(a).__name__} != {type(b).__name__}"
    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            if f.name == "basis":  # the FE basis is not stored (None once read back)
                continue
            assert_same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, f"{where}: dtype or shape"
        assert a.tobytes() == b.tobytes(), f"{where}: values differ"
    elif sp.issparse(a):
        for attr in ("data", "indices", "indptr"):
            assert_same(getattr(a, attr), getattr(b, attr), f"{where}.{attr}")
        assert a.shape == b.shape, f"{where}: shape"
    elif isinstance(a, dict):
        assert list(a) == list(b), f"{where}: keys"
        for k in a:
            assert_same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, tuple | list):
        assert len(a) == len(b), f"{where}: length"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and np.isnan(a):
        assert np.isnan(b), f"{where}: nan"
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


# ----------------------------------------------------------------------------- the codec
@dataclass(frozen=True)
class _Every:
    """A field of every kind the codec knows."""

    array: np.ndarray
    ints: np.ndarray
    matrix: sp.csr_matrix
    named: dict[str, np.ndarray]
    names: tuple[str, ...]
    counts: tuple[int, ...]
    values: tuple[float, ...]
    parts: tuple[sp.csr_matrix, ...]
    number: float
    count: int
    flag: bool
    label: str
    scalar: np.float64
    nothing: None = None
    empty: tuple[str, ...] = field(default=())


def _every() -> _Every:
    rng = np.random.default_rng(0)
    m = sp.random(5, 4, density=0.4, random_state=1, format="csr")
    return _Every(
        array=rng.standard_normal((3, 2)),
        ints=np.arange(4, dtype=np.int64),
        matrix=m,
        named={"M1": rng.standard_normal(3), "M2": np.zeros((0, 3))},
        names=("primary", "secondary"),
        counts=(1, 2, 3),
        values=(0.1, 1e-300, -2.5),
        parts=(m, 2 * m),
        number=float(np.nextafter(1.0, 2.0)),
        count=7,
        flag=True,
        label="clamped",
        scalar=np.float64(0.3),
    )


def test_every_kind_round_trips_bit_for_bit() -> None:
    value = _every()
    assert_same(unpack(_Every, pack(value)), value)


def test_a_missing_or_unknown_field_is_a_codec_error() -> None:
    arrays = pack(_every(), skip=("label",))
    with pytest.raises(CodecError, match=r"missing \['label'\]"):
        unpack(_Every, arrays)
    assert unpack(_Every, arrays, label="clamped").label == "clamped"
    with pytest.raises(CodecError, match=r"unknown \['extra'\]"):
        unpack(_Every, pack(_every()), extra=1)
    with pytest.raises(CodecError):
        unpack(_Every, {"array": np.zeros(2)})  # no kinds: not arrays of pack


def test_a_field_of_an_unknown_kind_is_refused_where_it_is_written() -> None:
    @dataclass
    class Holder:
        thing: object

    with pytest.raises(TypeError, match=r"Holder\.thing: no array codec for a set"):
        pack(Holder({1, 2}))


def test_nested_values_travel_under_their_prefix() -> None:
    inner = pack(_every())
    outer = {**nest("inner", inner), "x": np.ones(2)}
    assert_same(unpack(_Every, part("inner", outer)), _every())


# ----------------------------------------------------------------------------- the types
def test_telescope_model_and_its_parts_round_trip(telescope_model) -> None:
    m = telescope_model
    assert_same(TelescopeMesh.from_arrays(m.mesh.to_arrays()), m.mesh)
    asm = Assembly.from_arrays(m.assembly.to_arrays())
    assert asm.basis is None
    assert_same(asm, m.assembly)
    back = TelescopeModel.from_arrays(m.to_arrays(), m.design, 0.5)
    assert_same(dataclasses.replace(back, seconds=m.seconds), m)
    assert back.seconds == {"cache": 0.5}


def test_modes_round_trip(telescope_clamped_modes) -> None:
    modes = telescope_clamped_modes
    assert modes.effective_mass is not None
    assert_same(Modes.from_arrays(modes.to_arrays()), modes)
    free = dataclasses.replace(modes, effective_mass=None, boundary="free")
    assert_same(Modes.from_arrays(free.to_arrays()), free)


def test_superelement_round_trip(telescope_superelement, reference_payload) -> None:
    se = telescope_superelement
    assert_same(Superelement.from_arrays(se.to_arrays()), se)
    rigid = Superelement.from_rigid(reference_payload)
    assert_same(Superelement.from_arrays(rigid.to_arrays()), rigid)


def test_search_outcome_and_optimal_set_round_trip() -> None:
    oset = OptimalSet(
        dimension=1,
        free=("base_radius",),
        ranges={"base_radius": (0.2, float(np.nextafter(0.5, 1.0)))},
        members=({"base_radius": 0.2, "height": 0.1}, {"base_radius": 0.5, "height": 0.1}),
        member_kappa=(1.0000000000000002, 1.0),
        points=12,
        tolerance=1e-6,
    )
    assert_same(OptimalSet.from_arrays(oset.to_arrays()), oset)
    outcome = SearchOutcome(np.array([0.2, 0.1]), 1.25, (100, 20, 30), 0.4, 1.2500001, oset)
    assert_same(SearchOutcome.from_arrays(outcome.to_arrays()), outcome)
    with pytest.raises(CodecError, match="OptimalSet"):
        OptimalSet.from_arrays({"optimal_set": np.asarray('{"dimension": 1}')})
