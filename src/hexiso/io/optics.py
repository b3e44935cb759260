"""``[optics]``: the wavelength, the detector and the wavefront requirement of the image
quality (docs/wavefront.md).

    [optics]
    wavelength_nm = 550.0        # the Strehl ratios' wavelength
    pixel_pitch_um = 10.0        # the detector's pixel pitch: the jitter MTF at Nyquist
    zernike_terms = 36           # Noll's Z_1 .. Z_36 fitted to each mirror
    wfe_requirement_nm = 20.0    # RMS wavefront error (Z5 and up), optional
"""

from __future__ import annotations

from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader
from hexiso.optics.image_quality import OpticsSettings

__all__ = ["OPTICS_KEYS", "read_optics"]

OPTICS_KEYS = ("wavelength_nm", "pixel_pitch_um", "zernike_terms", "wfe_requirement_nm")


def read_optics(section: SectionReader | None) -> OpticsSettings:
    """``[optics]`` (the defaults without it).

    Raises
    ------
    ConfigError
        Naming the key, the value and what is accepted.
    """
    if section is None:
        return OpticsSettings()
    r = SectionReader(section.name, section.table, OPTICS_KEYS)
    lam = r.number("wavelength_nm", 550.0, minimum=100.0, maximum=30000.0, unit="nm")
    pitch = r.number("pixel_pitch_um", 10.0, minimum=0.1, maximum=1000.0, unit="um")
    terms = r.integer("zernike_terms", 36, minimum=4, maximum=231)
    req = None
    if r.has("wfe_requirement_nm"):
        req = 1e-9 * r.number("wfe_requirement_nm", minimum=0.0, maximum=1e6, strict=True,
                              unit="nm")  # fmt: skip
    r.finish()
    try:
        return OpticsSettings(1e-9 * lam, 1e-6 * pitch, terms, req)
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None
