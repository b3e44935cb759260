"""Disturbance sources of a jitter budget: reaction wheels, cryocoolers, measured spectra.

Every source gives its load as a one-sided 6x6 cross-spectral density at a point of the
bus frame (a wrench at a reference point, or an acceleration), its band and its mean
square in a band; tonal sources also give their lines as phasors
(docs/disturbances.md).
"""

from hexiso.disturbance.base import (
    KINDS,
    Source,
    TonalSource,
    ToneLines,
    ToneSweep,
    rotation_from_axis,
    wrench_map,
)
from hexiso.disturbance.cryocooler import Cryocooler, line_shape, line_shape_integral
from hexiso.disturbance.measured import LOCATIONS, MeasuredSpectrum, loglog_integral
from hexiso.disturbance.wheel import (
    ITHACO_E_WHEEL,
    PYRAMID_AZIMUTHS_DEG,
    WHEEL_KINDS,
    WHEEL_MODELS,
    WHEELS_NAME,
    HarmonicSeries,
    ReactionWheels,
    Wheel,
    WheelTable,
    pyramid_wheels,
)

__all__ = [
    "ITHACO_E_WHEEL",
    "KINDS",
    "LOCATIONS",
    "PYRAMID_AZIMUTHS_DEG",
    "WHEELS_NAME",
    "WHEEL_KINDS",
    "WHEEL_MODELS",
    "Cryocooler",
    "HarmonicSeries",
    "MeasuredSpectrum",
    "ReactionWheels",
    "Source",
    "TonalSource",
    "ToneLines",
    "ToneSweep",
    "Wheel",
    "WheelTable",
    "line_shape",
    "line_shape_integral",
    "loglog_integral",
    "pyramid_wheels",
    "rotation_from_axis",
    "wrench_map",
]
