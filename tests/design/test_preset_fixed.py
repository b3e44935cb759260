"""The fixed values of the note's presets: the file's, or the note's with ``override``."""

from __future__ import annotations

from dataclasses import replace

import pytest
from note_problems import FIXED, PAYLOAD

from hexiso.design import FILE_FIXED, NOTE_FIXED, preset
from hexiso.errors import InputError

NOTE_RP = 0.178  # m, R_P of the note's problems (note, LDI constraint list and Table 1)


@pytest.mark.parametrize("name", ["note-ldi", "note-di"])
def test_file_value_kept_and_labelled(name):
    p = preset(name, PAYLOAD, {**FIXED, "payload_radius": 0.25})
    assert p.fixed["payload_radius"] == 0.25
    assert p.fixed_from["payload_radius"] == "file" and p.replaced == {}
    report = p.fixed_report()
    assert report["payload_radius"] == {"value": 0.25, "from": "file"}
    assert set(report) == {"payload_radius", "payload_offset"}  # the others are varied


@pytest.mark.parametrize("name", ["note-ldi", "note-di"])
def test_override_takes_the_note_value(name):
    p = preset(name, PAYLOAD, {**FIXED, "payload_radius": 0.25}, override=True)
    assert p.fixed["payload_radius"] == NOTE_RP
    assert p.fixed_from["payload_radius"] == "preset"
    assert p.replaced == {"payload_radius": 0.25}
    assert p.fixed_report()["payload_radius"]["file_value"] == 0.25


def test_missing_value_is_the_note_one():
    fixed = {k: v for k, v in FIXED.items() if k not in ("payload_radius", "payload_offset")}
    p = preset("note-di", PAYLOAD, fixed)
    assert p.fixed["payload_radius"] == NOTE_RP and p.fixed["payload_offset"] == 0.0
    assert p.fixed_from == {"payload_radius": "preset", "payload_offset": "preset"}


def test_the_note_values_and_what_files_give():
    assert NOTE_FIXED == {"payload_radius": NOTE_RP, "payload_offset": 0.0}
    assert FILE_FIXED == ("payload_radius",)


def test_a_bad_source_is_refused():
    p = preset("note-di", PAYLOAD, FIXED)
    with pytest.raises(InputError, match=r"fixed_from\.payload_radius"):
        replace(p, fixed_from={"payload_radius": "somewhere"})
