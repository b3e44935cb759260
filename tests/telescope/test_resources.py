"""The telescope's memory estimate, checked before any mesh (telescope.resources)."""

from __future__ import annotations

import pytest

from hexiso.errors import InputError
from hexiso.telescope.design import TelescopeDesign
from hexiso.telescope.geometry import estimate_dofs
from hexiso.telescope.resources import (
    BYTES_PER_DOF,
    MEMORY_LIMIT_BYTES,
    check_memory,
    estimate_memory,
)


def test_estimate_is_dofs_times_bytes_per_dof():
    d = TelescopeDesign()
    assert estimate_memory(d, 0.1) == estimate_dofs(d, 0.1) * BYTES_PER_DOF
    # Measured peak of `hexiso telescope --mesh-size 45` (module docstring): 961 MB; the
    # estimate must not be below it.
    assert estimate_memory(d, 0.045) >= 961e6


def test_estimate_grows_as_the_mesh_refines():
    d = TelescopeDesign()
    sizes = [0.1, 0.045, 0.02, 0.01]
    need = [estimate_memory(d, h) for h in sizes]
    assert need == sorted(need) and need[-1] > 10 * need[0]


def test_default_and_quick_meshes_pass():
    d = TelescopeDesign()
    assert check_memory(d) < MEMORY_LIMIT_BYTES
    assert check_memory(d, 0.1) < MEMORY_LIMIT_BYTES


def test_fine_mesh_refused_with_the_estimate():
    with pytest.raises(InputError) as exc:
        check_memory(TelescopeDesign(), 0.002, name="--mesh-size")
    msg = str(exc.value)
    assert msg.startswith("--mesh-size = 2.0: a coarser mesh: about ")
    assert "GiB estimated" in msg and "16 GiB" in msg


def test_a_lower_limit_refuses_the_default_mesh():
    with pytest.raises(InputError, match=r"telescope\.mesh_size_mm"):
        check_memory(TelescopeDesign(), limit=10**6, name="telescope.mesh_size_mm")
