"""Line-of-sight sensitivity of a Cassegrain telescope (note Eq. 19).

The image motion on the detector is linear in the rigid-body motions of the optics:
``[dx, dy] = L_img T_optics`` with ``T_optics`` stacking the motions
``[Tx, Ty, Tz, Rx, Ry, Rz]`` of M1, M2 and the detector, each about its own vertex
(docs/jitter.md, section "From structure to line of sight"). This module gives L_img
in two independent ways:

- :func:`first_order_sensitivity`: the first-order (paraxial) coefficients from the
  prescription;
- :func:`traced_sensitivity`: finite differences of a sequential ray trace through the
  real conic mirrors (:func:`trace_image`), with a paraxial ring of rays (which must
  reproduce the first-order coefficients) or a full-aperture bundle (the centroid of the
  real spot, aberrations included).

Frame: the optical frame has its z axis along the optical axis, pointing to the sky,
and the same x and y as {P}; starlight travels along -z. Image motion is measured in
the detector's own axes (what the detector sees): moving the detector by +dx moves the
image by -dx.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.frames import skew
from hexiso.errors import InputError
from hexiso.structure.prescription import Aperture, CassegrainPrescription

__all__ = [
    "OPTICS",
    "SENSITIVITY_COLUMNS",
    "SENSITIVITY_ROWS",
    "CassegrainOptics",
    "first_order_sensitivity",
    "prescription_sensitivity",
    "trace_image",
    "traced_sensitivity",
]

Array = NDArray[np.float64]

#: The optics whose rigid-body motions drive the line of sight, in column-block order.
OPTICS = ("m1", "m2", "detector")
_DOF = ("Tx", "Ty", "Tz", "Rx", "Ry", "Rz")
#: Column labels of L_img: optic.DOF (m for translations, rad for rotations).
SENSITIVITY_COLUMNS = tuple(f"{o}.{d}" for o in OPTICS for d in _DOF)
#: Row labels of L_img: image motion on the detector (m).
SENSITIVITY_ROWS = ("dx", "dy")


@dataclass(frozen=True)
class CassegrainOptics:
    """The optical layout used by the ray tracer, in the optical frame.

    Attributes
    ----------
    primary_radius : float
        Vertex radius of curvature of M1 (concave), m.
    primary_conic : float
        Conic constant of M1 (-1: paraboloid).
    secondary_radius : float
        Vertex radius of curvature of M2 (convex, magnitude), m.
    secondary_conic : float
        Conic constant of M2.
    separation : float
        d, M1 vertex to M2 vertex, m.
    back_focal_distance : float
        Distance of the focus behind the M1 vertex, m.
    aperture_radius : float
        Outer radius of the M1 clear aperture, m.
    hole_radius : float
        Radius of the central obscuration (hole / secondary shadow), m.
    efl : float
        Effective focal length, m.
    m2_image_distance : float
        q, distance from M2 to the focus, m.
    magnification : float
        Secondary magnification m.
    """

    primary_radius: float
    primary_conic: float
    secondary_radius: float
    secondary_conic: float
    separation: float
    back_focal_distance: float
    aperture_radius: float
    hole_radius: float
    efl: float
    m2_image_distance: float
    magnification: float

    @classmethod
    def from_prescription(cls, p: CassegrainPrescription[float]) -> CassegrainOptics:
        """The layout of a :class:`~hexiso.structure.prescription.CassegrainPrescription`
        with its aperture (a telescope's)."""
        obscuration = max(0.5 * p.primary_hole_diameter, 0.5 * p.secondary_diameter)
        return cls(
            primary_radius=p.primary_radius,
            primary_conic=p.primary_conic,
            secondary_radius=p.secondary_radius,
            secondary_conic=p.secondary_conic,
            separation=p.separation,
            back_focal_distance=p.back_focal_distance,
            aperture_radius=0.5 * p.primary_diameter,
            hole_radius=obscuration,
            efl=p.efl,
            m2_image_distance=p.secondary_image_distance,
            magnification=p.magnification,
        )

    @property
    def vertices(self) -> Array:
        """Vertex positions of M1, M2 and the detector on the axis, (3, 3), m."""
        return np.array(
            [[0.0, 0.0, 0.0], [0.0, 0.0, self.separation], [0.0, 0.0, -self.back_focal_distance]]
        )


def first_order_sensitivity(optics: CassegrainOptics) -> Array:
    """L_img from the first-order coefficients.

    See docs/jitter.md, section "From structure to line of sight".

    Parameters
    ----------
    optics : CassegrainOptics

    Returns
    -------
    (2, 18) ndarray
        Rows dx, dy (m); columns :data:`SENSITIVITY_COLUMNS` (per m or per rad).

    Notes
    -----
    Image shift per unit motion: M1 decenter m, M1 tilt 2 f, M2 decenter 1 - m, M2 tilt
    2 q, detector decenter -1, with f = m f1 the EFL and q = m (f1 - d). The signs in
    these axes (a tilt Ry about +y turns a mirror's normal towards +x) follow from the
    reflection law: M1 tilt +2f, M2 tilt -2q. A rotation Rx acts on y with the opposite
    sign of Ry on x. Piston, despace and rotations about the axis do not move an on-axis
    image to first order.
    """
    return _first_order(optics.magnification, optics.efl, optics.m2_image_distance)


def prescription_sensitivity(prescription: CassegrainPrescription[Aperture]) -> Array:
    """L_img of a Cassegrain from its first-order prescription (f1, d, m).

    See docs/jitter.md, section "From structure to line of sight", and
    :func:`first_order_sensitivity`: EFL f = m f1, q = m (f1 - d).

    Parameters
    ----------
    prescription : CassegrainPrescription
        With or without its aperture (only f1, d and m are used; m, m, 1).

    Returns
    -------
    (2, 18) ndarray
        Rows dx, dy (m); columns :data:`SENSITIVITY_COLUMNS` (per m or per rad).
    """
    p = prescription
    f1, d, m = float(p.primary_focal_length), float(p.separation), float(p.magnification)
    return _first_order(m, m * f1, m * (f1 - d))


def _first_order(m: float, f: float, q: float) -> Array:
    """L_img from the magnification m, the EFL f (m) and the M2-to-focus distance q (m)."""
    L = np.zeros((2, 18))
    per_optic = {
        "m1": (m, 2.0 * f),
        "m2": (1.0 - m, -2.0 * q),
        "detector": (-1.0, 0.0),
    }
    for i, name in enumerate(OPTICS):
        decenter, tilt = per_optic[name]
        c = 6 * i
        L[0, c + 0] = decenter  # Tx -> dx
        L[1, c + 1] = decenter  # Ty -> dy
        L[0, c + 4] = tilt  # Ry -> dx
        L[1, c + 3] = -tilt  # Rx -> dy
    return L


# ------------------------------------------------------------------------ ray tracing
def _motion(T: Array) -> tuple[Array, Array]:
    """Translation and (exact) rotation matrix of a small rigid motion [t, theta]."""
    t = T[:3]
    theta = T[3:]
    angle = float(np.linalg.norm(theta))
    if angle == 0.0:
        return t, np.eye(3)
    k = skew(theta / angle)
    R = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    return t, R


def _reflect_conic(
    origins: Array, dirs: Array, vertex: Array, R: Array, radius: float, conic: float
) -> tuple[Array, Array]:
    """Intersect rays with a conic mirror and reflect them.

    The surface, in its local frame (vertex at the origin, axis z), is
    ``x^2 + y^2 - 2 radius z + (1 + conic) z^2 = 0``; ``R`` rotates local to optical
    axes and ``vertex`` is its position.
    """
    o = (origins - vertex) @ R  # to local: R^T (p - v)
    d = dirs @ R
    a1 = 1.0 + conic
    A = d[:, 0] ** 2 + d[:, 1] ** 2 + a1 * d[:, 2] ** 2
    B = 2 * (o[:, 0] * d[:, 0] + o[:, 1] * d[:, 1] - radius * d[:, 2] + a1 * o[:, 2] * d[:, 2])
    C = o[:, 0] ** 2 + o[:, 1] ** 2 - 2 * radius * o[:, 2] + a1 * o[:, 2] ** 2
    # The root nearest the vertex sheet: use the numerically stable form.
    disc = np.sqrt(np.maximum(B**2 - 4 * A * C, 0.0))
    q = -0.5 * (B + np.sign(B) * disc)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(A != 0, q / A, np.inf)
        t2 = np.where(q != 0, C / q, np.inf)
    t = np.where((t1 > 1e-12) & ((t1 < t2) | (t2 <= 1e-12)), t1, t2)
    # Keep the intersection on the sheet through the vertex (|z| small compared to radius).
    p = o + t[:, None] * d
    n = np.column_stack([-2 * p[:, 0], -2 * p[:, 1], 2 * radius - 2 * a1 * p[:, 2]])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    dr = d - 2 * np.sum(d * n, axis=1, keepdims=True) * n
    return p @ R.T + vertex, dr @ R.T


def _pupil_rays(optics: CassegrainOptics, mode: str) -> Array:
    """Entrance-pupil points (x, y) of the bundle, m."""
    if mode == "paraxial":
        r = np.array([1e-3 * optics.aperture_radius])
    elif mode == "full":
        r = np.sqrt(np.linspace(optics.hole_radius**2, optics.aperture_radius**2, 8))[1:-1]
    else:
        raise InputError("rays", mode, "'paraxial' or 'full'")
    az = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    rr, aa = np.meshgrid(r, az)
    return np.column_stack([(rr * np.cos(aa)).ravel(), (rr * np.sin(aa)).ravel()])


def trace_image(
    optics: CassegrainOptics,
    motions: ArrayLike | None = None,
    *,
    rays: str = "full",
    star_direction: ArrayLike = (0.0, 0.0, -1.0),
) -> Array:
    """Trace a star's light through the (moved) telescope; the image centroid.

    Parameters
    ----------
    optics : CassegrainOptics
    motions : (3, 6) array_like, optional
        Rigid-body motions [Tx, Ty, Tz, Rx, Ry, Rz] (m, rad) of M1, M2 and the detector,
        each about its own vertex; zeros by default.
    rays : {"full", "paraxial"}
        A full annular aperture bundle, or a thin paraxial ring.
    star_direction : (3,) array_like
        Direction of the incoming light (unit vector; on axis by default).

    Returns
    -------
    (2,) ndarray
        The centroid of the ray hits in the detector plane, in detector axes, m.
    """
    T = np.zeros((3, 6)) if motions is None else np.asarray(motions, float).reshape(3, 6)
    v = optics.vertices
    xy = _pupil_rays(optics, rays)
    n = xy.shape[0]
    d0 = np.asarray(star_direction, float)
    d0 = d0 / np.linalg.norm(d0)
    dirs = np.tile(d0, (n, 1))
    start_z = optics.separation + 0.5  # above the secondary
    origins = np.column_stack([xy, np.full(n, start_z)])
    # M1
    t1, R1 = _motion(T[0])
    p, d = _reflect_conic(origins, dirs, v[0] + t1, R1, optics.primary_radius, optics.primary_conic)
    # M2: convex towards -z; local axis points +z, centre of curvature above it.
    t2, R2 = _motion(T[1])
    p, d = _reflect_conic(p, d, v[1] + t2, R2, optics.secondary_radius, optics.secondary_conic)
    # Detector plane: local z normal; hit point in detector axes.
    t3, R3 = _motion(T[2])
    origin = v[2] + t3
    normal = R3[:, 2]
    s = ((origin - p) @ normal) / (d @ normal)
    hit = p + s[:, None] * d
    local = (hit - origin) @ R3
    return np.asarray(local[:, :2].mean(axis=0))


def traced_sensitivity(
    optics: CassegrainOptics, *, rays: str = "full", step: float = 1e-7
) -> Array:
    """L_img by central finite differences of :func:`trace_image`.

    Parameters
    ----------
    optics : CassegrainOptics
    rays : {"full", "paraxial"}
        The bundle traced (see :func:`trace_image`).
    step : float
        The perturbation, m or rad.

    Returns
    -------
    (2, 18) ndarray
        As :func:`first_order_sensitivity`.
    """
    L = np.zeros((2, 18))
    for j in range(18):
        T = np.zeros(18)
        T[j] = step
        plus = trace_image(optics, T.reshape(3, 6), rays=rays)
        minus = trace_image(optics, -T.reshape(3, 6), rays=rays)
        L[:, j] = (plus - minus) / (2 * step)
    return L
