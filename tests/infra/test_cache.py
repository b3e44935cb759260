"""The model cache: entries keyed by their inputs, checked before use, rebuilt when bad.

A built telescope read back from the cache is the one built, bit for bit; a tampered,
truncated or foreign entry is rejected, removed and rebuilt; `--no-cache` stores nothing;
`hexiso cache info|clear`.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.infra.cache import CACHE_ENV, ModelCache, key_digest
from hexiso.telescope import default_design
from hexiso.telescope.cached import (
    telescope_model,
    telescope_modes,
    telescope_superelement,
)

#: A very coarse telescope (element size, m): the cache's behaviour, not the model's
#: accuracy, is under test.
MESH = 0.15


def _entry(cache: ModelCache, kind: str, key: dict) -> Path:
    assert cache.root is not None
    return cache.root / kind / key_digest(key)


def test_put_get_round_trip_and_key_sensitivity(tmp_path: Path) -> None:
    cache = ModelCache(tmp_path)
    key = {"a": 1.0, "b": [1, 2]}
    arrays = {"x": np.arange(6.0).reshape(2, 3), "names": np.asarray(["p", "q"])}
    assert cache.put("thing", key, arrays)
    got = cache.get("thing", key)
    assert got is not None
    assert np.array_equal(got["x"], arrays["x"]) and got["x"].dtype == np.float64
    assert list(got["names"]) == ["p", "q"]
    # one ulp in the key is another entry
    assert cache.get("thing", {"a": float(np.nextafter(1.0, 2.0)), "b": [1, 2]}) is None
    assert cache.get("other", key) is None
    assert ModelCache.disabled().get("thing", key) is None
    assert not ModelCache.disabled().put("thing", key, arrays)


@pytest.fixture(scope="module")
def filled(tmp_path_factory: pytest.TempPathFactory) -> tuple[ModelCache, object, object]:
    """A cache holding a coarse telescope, its clamped modes and its superelement, and
    what was built (cold)."""
    cache = ModelCache(tmp_path_factory.mktemp("cache"))
    built = telescope_model(default_design(), MESH, cache)
    modes = telescope_modes(built, "clamped", 5, cache)
    se = telescope_superelement(built, cache, 800.0)
    assert not built.from_cache
    return cache, built, (modes, se)


def test_warm_equals_cold_bit_for_bit(filled: tuple) -> None:
    cache, cold, (modes, se) = filled
    warm = telescope_model(default_design(), MESH, cache)
    assert warm.from_cache
    a, b = cold.model, warm.model
    for name in ("K", "M"):
        A, B = getattr(a, name), getattr(b, name)
        assert (A != B).nnz == 0 and A.dtype == B.dtype
    assert np.array_equal(a.mesh.nodes, b.mesh.nodes)
    assert np.array_equal(a.interface_map, b.interface_map)
    assert a.mesh.part_names == b.mesh.part_names
    assert a.mass_properties().mass == b.mass_properties().mass
    m2 = telescope_modes(warm, "clamped", 5, cache)
    assert np.array_equal(m2.frequencies_hz, modes.frequencies_hz)
    assert np.array_equal(m2.shapes, modes.shapes)
    assert np.array_equal(m2.effective_mass, modes.effective_mass)
    assert m2.part_names == modes.part_names and m2.boundary == "clamped"
    se2 = telescope_superelement(warm, cache, 800.0)
    assert np.array_equal(se2.mass, se.mass) and np.array_equal(se2.stiffness, se.stiffness)
    assert se2.part_of_mode == se.part_of_mode and se2.cutoff_hz == se.cutoff_hz
    assert set(se2.recovery) == set(se.recovery)
    for k in se.recovery:
        assert np.array_equal(se2.recovery[k], se.recovery[k])
    # a bare model (no key) is reduced without the cache, to the same superelement
    bare = telescope_superelement(warm.model, cache, 800.0)
    assert np.array_equal(bare.stiffness, se.stiffness)


def _tamper_data(folder: Path) -> None:
    data = bytearray((folder / "data.npz").read_bytes())
    data[len(data) // 2] ^= 0x01  # one bit, inside an array
    (folder / "data.npz").write_bytes(bytes(data))


def test_a_tampered_telescope_entry_is_rejected_and_rebuilt(tmp_path: Path) -> None:
    notes: list[str] = []
    cache = ModelCache(tmp_path, notify=notes.append)
    design = default_design()
    cold = telescope_model(design, MESH, cache)
    _tamper_data(_entry(cache, "telescope", cold.key))
    again = telescope_model(design, MESH, cache)
    assert not again.from_cache  # rebuilt, not trusted
    assert len(cache.rejected) == 1 and "SHA-256" in notes[0]
    assert (again.model.K != cold.model.K).nnz == 0
    # the rebuilt entry is stored again and is good
    third = telescope_model(design, MESH, cache)
    assert third.from_cache and len(cache.rejected) == 1
    assert (third.model.K != cold.model.K).nnz == 0


@pytest.mark.parametrize(
    ("damage", "reason"),
    [
        ("bit", "SHA-256"),
        ("truncated", "SHA-256"),
        ("entry", "unreadable"),
        ("foreign", "other inputs"),
        ("kind", "another format or kind"),
    ],
)
def test_every_damage_is_rejected(tmp_path: Path, damage: str, reason: str) -> None:
    notes: list[str] = []
    cache = ModelCache(tmp_path, notify=notes.append)
    key = {"n": 1}
    cache.put("thing", key, {"x": np.arange(1000.0)})
    folder = _entry(cache, "thing", key)
    if damage == "bit":
        _tamper_data(folder)
    elif damage == "truncated":
        data = (folder / "data.npz").read_bytes()
        (folder / "data.npz").write_bytes(data[: len(data) // 3])
    elif damage == "entry":
        (folder / "entry.json").write_text("{not json", encoding="utf-8")
    elif damage == "foreign":  # an entry made for other inputs, placed under this name
        cache.put("thing", {"n": 2}, {"x": np.zeros(1000)})
        shutil.rmtree(folder)
        shutil.copytree(_entry(cache, "thing", {"n": 2}), folder)
    else:  # the same entry moved under another kind
        cache.put("other", key, {"x": np.zeros(1)})
        shutil.rmtree(_entry(cache, "other", key))
        shutil.copytree(folder, _entry(cache, "other", key))
        folder = _entry(cache, "other", key)
    kind = folder.parent.name
    assert cache.get(kind, key) is None
    assert cache.rejected == [f"{kind}/{key_digest(key)[:16]}"]
    assert reason in notes[0]
    assert not folder.exists()  # removed, so that the next run rebuilds it


def test_entry_records_key_and_hash(filled: tuple) -> None:
    cache, built, _ = filled
    folder = _entry(cache, "telescope", built.key)
    entry = json.loads((folder / "entry.json").read_text(encoding="utf-8"))
    assert json.loads(entry["key"])["mesh_size_m"] == MESH
    assert set(json.loads(entry["key"])["versions"]) >= {"hexiso", "numpy", "gmsh"}
    assert entry["bytes"] == (folder / "data.npz").stat().st_size
    kinds = sorted(e.kind for e in cache.entries())
    assert kinds == ["modes", "superelement", "telescope"]


def test_unwritable_cache_goes_on_without_it(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    notes: list[str] = []
    cache = ModelCache(blocker / "cache", notify=notes.append)  # a file in the path
    assert not cache.put("thing", {"a": 1}, {"x": np.zeros(2)})
    assert not cache.put("thing", {"a": 2}, {"x": np.zeros(2)})
    assert len(notes) == 1 and "cannot be written" in notes[0]


def test_cli_cache_info_clear_and_no_cache(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    root = tmp_path / "c"
    monkeypatch.setenv(CACHE_ENV, str(root))
    size = str(MESH * 1e3)
    assert main(["telescope", "--mesh-size", size, "--modes", "2", "--json", "--no-cache"]) in (
        0,
        1,
    )
    capsys.readouterr()
    assert main(["cache", "info", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["entries"] == []  # --no-cache stored nothing
    assert main(["telescope", "--mesh-size", size, "--modes", "2", "--json"]) in (0, 1)
    cold = json.loads(capsys.readouterr().out)
    assert main(["telescope", "--mesh-size", size, "--modes", "2", "--json"]) in (0, 1)
    warm = json.loads(capsys.readouterr().out)
    assert warm["clamped_modes_hz"] == cold["clamped_modes_hz"]
    assert warm["free_modes_hz"] == cold["free_modes_hz"]
    assert main(["cache", "info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["folder"] == str(root)
    assert sorted(e["kind"] for e in info["entries"]) == ["modes", "modes", "telescope"]
    (root / "notes").mkdir()  # a folder of the user's in a shared cache folder
    (root / "notes" / "keep.txt").write_text("mine")
    assert main(["cache", "clear"]) == 0
    assert "removed 3 entries" in capsys.readouterr().out
    assert ModelCache(root).entries() == []
    assert (root / "notes" / "keep.txt").read_text() == "mine"  # clear removes entries only


def test_clamped_modes_of_the_reduction_equal_a_separate_solve(filled: tuple) -> None:
    """The study's clamped modes are the first of the Craig-Bampton fixed-interface set:
    the same eigenpairs as a separate solve for those modes (round-off), and the same
    superelement as the reduction alone (bit for bit)."""
    from hexiso.telescope.cached import clamped_modes_and_superelement

    _, built, (modes, se) = filled
    pair = clamped_modes_and_superelement(built, 5, ModelCache.disabled(), 800.0)
    cm, se2 = pair.modes, pair.superelement
    np.testing.assert_allclose(cm.frequencies_hz, modes.frequencies_hz, rtol=1e-10)
    assert np.array_equal(se2.stiffness, se.stiffness) and np.array_equal(se2.mass, se.mass)
    # effective mass: per direction over the five modes (a degenerate pair may be another
    # basis of its plane, its sum is not); kg and kg m^2
    f = modes.frequencies_hz
    all_f = se.modal_frequencies_hz
    assert all_f[5] > f[4] * (1 + 1e-6)  # no pair split at the fifth mode
    np.testing.assert_allclose(
        cm.effective_mass.sum(axis=0), modes.effective_mass.sum(axis=0), rtol=1e-8, atol=1e-12
    )


def test_a_cached_design_search_gives_the_same_result(tmp_path: Path) -> None:
    """The study's optimisations through the cache: the second run reads the search and
    re-evaluates the optimum, equal field for field; another payload is another entry."""
    from hexiso.core.payload import RigidPayload
    from hexiso.design import optimize
    from hexiso.design.cached import cached_optimize
    from hexiso.reference import REFERENCE_PAYLOAD
    from hexiso.services.design import QUICK_SEARCH, note_problem

    payload = RigidPayload(
        REFERENCE_PAYLOAD["mass"], REFERENCE_PAYLOAD["center_of_mass"], REFERENCE_PAYLOAD["inertia"]
    )
    problem = note_problem("note-di", payload)
    cache = ModelCache(tmp_path)
    cold = cached_optimize(problem, cache, **QUICK_SEARCH)
    warm = cached_optimize(problem, cache, **QUICK_SEARCH)
    plain = optimize(problem, **QUICK_SEARCH)
    assert len(cache.misses) == 1 and len(cache.hits) == 1
    for r in (warm, plain):
        assert r.design == cold.design and r.kappa == cold.kappa
        assert np.array_equal(r.frequencies_hz, cold.frequencies_hz)
        assert r.optimal_set == cold.optimal_set
        assert r.certificate_kappa == cold.certificate_kappa
        assert r.evaluations == cold.evaluations
    heavier = note_problem("note-di", payload.shifted(0.001))
    cached_optimize(heavier, cache, **QUICK_SEARCH)
    assert len(cache.misses) == 2  # the payload is part of the key
    cached_optimize(problem, cache)  # and so is the effort
    assert len(cache.misses) == 3
