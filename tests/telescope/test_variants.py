"""The built-in telescope variants: the ``note`` variant meets its targets.

The note's support-frame resonance is 285 Hz (note section VI); the reference payload
(docs/theory.md, section 6, from note Tables 4-5) is 14.233 kg, I = diag(0.19728,
0.19728, 0.20323) kg m^2 about the CoM, CoM 35.92 mm above the interface plane. The
variant must give the first support-frame mode (interface clamped) within 3 % of 285 Hz,
the mass within 1 %, each principal inertia within 3 % and the CoM within 1 mm, at the
default mesh (45 mm, the study's and ``hexiso telescope``'s): one ``hexiso telescope
--variant note --json`` run per module (about 15 s).
"""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.errors import InputError
from hexiso.reference import REFERENCE_PAYLOAD
from hexiso.telescope import build_telescope
from hexiso.telescope.design import VARIANTS, TelescopeDesign, telescope_variant
from hexiso.telescope.tuning import TuningTarget, evaluate_targets

#: The note's support-frame resonance, Hz (note section VI).
NOTE_FRAME_HZ = 285.0
REF_MASS = REFERENCE_PAYLOAD["mass"]
REF_INERTIA = np.asarray(REFERENCE_PAYLOAD["inertia"])
REF_COM_Z = REFERENCE_PAYLOAD["center_of_mass"][2]


@pytest.fixture(scope="module")
def note_json():
    """``hexiso telescope --variant note --json`` at the default mesh (45 mm)."""
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = main(["telescope", "--variant", "note", "--json", "--modes", "8"])
    return status, json.loads(buf.getvalue())


def test_note_variant_meets_the_note_at_the_default_mesh(note_json):
    status, out = note_json
    assert out["variant"] == "note" and out["mesh_size_mm"] == pytest.approx(45.0)
    assert abs(out["mass"] / REF_MASS - 1) <= 0.01
    inertia = np.diag(np.asarray(out["inertia"]))
    assert np.all(np.abs(inertia / REF_INERTIA - 1) <= 0.03)
    assert abs(out["com_height_above_interface"] - REF_COM_Z) <= 1e-3
    frame = [
        f
        for f, p in zip(out["clamped_modes_hz"], out["mode_parts"], strict=True)
        if p == "support_frame"
    ]
    assert abs(frame[0] / NOTE_FRAME_HZ - 1) <= 0.03
    # the frame's mode is the first mode of all, as the acceptance checks require
    assert out["mode_parts"][0] == "support_frame"
    assert status == 0 and all(out["checks"].values())


def test_note_first_frame_mode_is_lateral(note_json):
    """The lateral pair (the mode the line of sight sees) is the first frame mode: the
    two x and y effective masses of the first two modes dominate their z and rz."""
    _, out = note_json
    me = np.asarray(out["clamped_effective_mass"])
    assert out["clamped_modes_hz"][1] == pytest.approx(out["clamped_modes_hz"][0], rel=1e-6)
    lateral = me[:2, 0] + me[:2, 1]
    assert np.all(lateral > 10 * me[:2, 2])


def test_note_variant_at_the_quick_mesh():
    """At the --quick mesh (150 mm) the mass properties still hold, and the first mode is
    still the frame's lateral one (the quick study's line of sight peaks there); the
    coarse mesh puts it higher than 285 Hz (docs/validation.md)."""
    from hexiso.study.inputs import QUICK_MESH_SIZE_MM

    targets = [
        TuningTarget("mass", 1.0, 1.0),
        TuningTarget("com_height", 0.0, 1.0),
        TuningTarget("inertia_xx", 1.0, 1.0),
        TuningTarget("inertia_zz", 1.0, 1.0),
        TuningTarget("frequency", 1.0, 1.0, mode=1),
        TuningTarget("frequency", 1.0, 1.0, part="support_frame", direction="lateral"),
    ]
    model = build_telescope(telescope_variant("note"), QUICK_MESH_SIZE_MM * 1e-3)
    values, chosen, _ = evaluate_targets(model, targets)
    assert abs(values[0] / REF_MASS - 1) <= 0.01
    assert abs(values[1] - REF_COM_Z) <= 1e-3
    assert abs(values[2] / REF_INERTIA[0] - 1) <= 0.03
    assert abs(values[3] / REF_INERTIA[2] - 1) <= 0.03
    assert chosen[5] == 0 and values[5] == values[4]


def test_variants_are_named_designs():
    assert telescope_variant("parametric") == TelescopeDesign()
    assert telescope_variant("parametric").variant == "parametric"
    note = telescope_variant("note")
    assert note.variant == "note" and note != TelescopeDesign()
    assert set(VARIANTS["note"]) <= {f for f in TelescopeDesign.__dataclass_fields__}
    with pytest.raises(InputError, match=r"telescope\.variant = 'hubble'"):
        telescope_variant("hubble")
