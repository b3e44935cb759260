"""Hexapod geometry: joints, the symmetric and cubic constructors, pose, struts, Jacobian.

Frames (docs/theory.md, section 0): {B} is the base frame with origin O_B at
the centre of the base joint plane; {P} is the payload frame with origin O_P at the
centre of the payload joint plane; z points from the base to the payload. At the nominal
pose O_P is at (0, 0, H) in {B} and {P} is not rotated.

A pose is ``q = [tx, ty, tz, gamma, beta, alpha]``: the position of O_P in {B} (m), and
the angles of the note's Appendix rotation ``R = Rz(alpha) Ry(beta) Rx(gamma)`` (rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.checks import finite, finite_array, positive
from hexiso.errors import GeometryError, InputError

__all__ = [
    "MAX_JACOBIAN_CONDITION",
    "Hexapod",
    "SymmetricParameters",
    "nominal_jacobian",
    "rotation_matrix",
    "strut_jacobian",
    "symmetric_joints",
]

#: Largest accepted condition number of the nominal Jacobian (2-norm). Past it the
#: hexapod is treated as singular: its stiffness matrix would be numerically rank
#: deficient for any practical strut stiffness.
MAX_JACOBIAN_CONDITION = 1.0e8

#: Smallest accepted distance between two joints of one platform, m.
MIN_JOINT_SEPARATION = 1.0e-9

Array = NDArray[np.float64]

#: What a pose argument accepts, for messages.
POSE_ACCEPTED = "a pose of 6 finite numbers [tx, ty, tz, gamma, beta, alpha], m and rad"


def rotation_matrix(gamma: float, beta: float, alpha: float) -> Array:
    """The note's Appendix rotation ``R = Rz(alpha) Ry(beta) Rx(gamma)``.

    Parameters
    ----------
    gamma, beta, alpha : float
        Rotations about x, y and z, rad.

    Returns
    -------
    (3, 3) ndarray
        Rotation from {P} to {B}.

    Notes
    -----
    The note's printed element (2, 3) is ``cos(alpha) sin(beta) cos(gamma) -
    cos(alpha) sin(gamma)``; the product of the three elementary rotations gives
    ``sin(alpha) sin(beta) cos(gamma) - cos(alpha) sin(gamma)`` (docs/theory.md,
    section "Conventions").
    """
    gamma = finite("gamma", gamma, unit="rad")
    beta = finite("beta", beta, unit="rad")
    alpha = finite("alpha", alpha, unit="rad")
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    cg, sg = math.cos(gamma), math.sin(gamma)
    return np.array(
        [
            [ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
            [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
            [-sb, cb * sg, cb * cg],
        ]
    )


@dataclass(frozen=True)
class SymmetricParameters:
    """The five parameters of the note's symmetric 6-6 hexapod.

    docs/theory.md, section 1.

    Attributes
    ----------
    payload_radius : float
        R_P, radius of the payload joint circle, m.
    base_radius : float
        R_B, radius of the base joint circle, m.
    payload_pair_angle_deg : float
        phi, angle between the two payload joints of a pair, deg.
    base_pair_angle_deg : float
        theta, angle between the two base joints of a pair, deg.
    height : float
        H, height of O_P above O_B at the nominal pose, m.
    """

    payload_radius: float
    base_radius: float
    payload_pair_angle_deg: float
    base_pair_angle_deg: float
    height: float

    @property
    def phi(self) -> float:
        """phi in rad."""
        return math.radians(self.payload_pair_angle_deg)

    @property
    def theta(self) -> float:
        """theta in rad."""
        return math.radians(self.base_pair_angle_deg)

    @property
    def half_difference(self) -> float:
        """beta = (theta - phi) / 2, rad: the only way the angles enter K and M."""
        return 0.5 * (self.theta - self.phi)

    def as_dict(self) -> dict[str, float]:
        """The design-file keys of the ``[hexapod]`` section."""
        return {
            "payload_radius": self.payload_radius,
            "base_radius": self.base_radius,
            "payload_pair_angle_deg": self.payload_pair_angle_deg,
            "base_pair_angle_deg": self.base_pair_angle_deg,
            "height": self.height,
        }


@dataclass(frozen=True, eq=False)
class Hexapod:
    """A 6-6 Gough-Stewart platform: six struts between payload and base joints.

    Strut ``i`` connects payload joint ``i`` to base joint ``i``.

    Attributes
    ----------
    payload_joints : (6, 3) ndarray
        Payload joint positions in {P}, m.
    base_joints : (6, 3) ndarray
        Base joint positions in {B}, m.
    height : float
        Nominal height of O_P above O_B, m.
    parameters : SymmetricParameters or None
        The symmetric parameters when built by :meth:`symmetric` (or :meth:`cubic`),
        None for a general geometry.

    Notes
    -----
    Construction checks the geometry: finite joints of shape (6, 3), distinct joints on
    each platform, no zero-length strut and a nominal Jacobian of full rank with a
    condition number below :data:`MAX_JACOBIAN_CONDITION`; otherwise a
    :class:`~hexiso.errors.GeometryError` names the problem.

    Examples
    --------
    The note's cubic hexapod (Table 4): R_P = R_B = 0.178 m, phi = 0, theta = 120 deg,
    H = R / sqrt(2); its struts are edges of a cube, 0.218 m long, the first three
    mutually orthogonal:

    >>> import numpy as np
    >>> from hexiso import Hexapod
    >>> cubic = Hexapod.cubic(0.178)
    >>> round(cubic.height, 4)
    0.1259
    >>> np.round(cubic.strut_lengths(), 4)
    array([0.218, 0.218, 0.218, 0.218, 0.218, 0.218])
    >>> u = cubic.unit_vectors()
    >>> bool(np.allclose(u[:3] @ u[:3].T, np.eye(3)))
    True

    Any symmetric design (the note's Table 1 LDI design: R_B = 0.2 m, H = 0.0951 m), and
    its Jacobian about O_P at the nominal pose:

    >>> ldi = Hexapod.symmetric(0.178, 0.2, 0.0, 120.0, 0.0951)
    >>> ldi.jacobian().shape
    (6, 6)
    >>> ldi.parameters.base_radius, ldi.parameters.height
    (0.2, 0.0951)
    """

    payload_joints: Array
    base_joints: Array
    height: float
    parameters: SymmetricParameters | None = field(default=None)

    def __post_init__(self) -> None:
        p = finite_array("payload_joints", self.payload_joints, (6, 3))
        b = finite_array("base_joints", self.base_joints, (6, 3))
        h = finite("height", self.height)
        p.setflags(write=False)
        b.setflags(write=False)
        object.__setattr__(self, "payload_joints", p)
        object.__setattr__(self, "base_joints", b)
        object.__setattr__(self, "height", h)
        # Joints may be shared by two struts (3-3 and 6-3 platforms such as the cubic
        # hexapod), but two struts may not share both ends.
        ends = np.hstack([p, b])
        d = np.linalg.norm(ends[:, None, :] - ends[None, :, :], axis=-1)
        d[np.diag_indices(6)] = np.inf
        i, j = np.unravel_index(np.argmin(d), d.shape)
        if d[i, j] < MIN_JOINT_SEPARATION:
            raise GeometryError(
                "payload_joints/base_joints",
                {"payload_joints": p.tolist(), "base_joints": b.tolist()},
                f"six distinct struts (struts {i + 1} and {j + 1} join the same joints)",
            )
        lengths = self.strut_lengths()
        if np.min(lengths) < MIN_JOINT_SEPARATION:
            n = int(np.argmin(lengths))
            raise GeometryError(
                "height",
                h,
                f"struts of non-zero length (payload joint {n + 1} coincides with its base "
                "joint at the nominal pose)",
            )
        J = self.jacobian()
        sv = np.linalg.svd(J, compute_uv=False)
        cond = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
        if not cond < MAX_JACOBIAN_CONDITION:
            what = "a geometry whose nominal Jacobian has full rank 6"
            rank = int(np.sum(sv > sv[0] * 1e-12))
            field_name = "hexapod"
            value: dict[str, float] = {"height": h}
            if self.parameters is not None:
                value = self.parameters.as_dict()
            raise GeometryError(
                field_name,
                value,
                f"{what} and condition number < {MAX_JACOBIAN_CONDITION:.0e} "
                f"(got rank {rank}, condition number {cond:.3g}): the platform is singular",
            )

    # ------------------------------------------------------------------ constructors
    @classmethod
    def symmetric(
        cls,
        payload_radius: float,
        base_radius: float,
        payload_pair_angle_deg: float,
        base_pair_angle_deg: float,
        height: float,
    ) -> Hexapod:
        """The note's symmetric 6-6 hexapod with mirror pairing (docs/theory.md, section 1).

        Parameters
        ----------
        payload_radius : float
            R_P, m (> 0).
        base_radius : float
            R_B, m (> 0).
        payload_pair_angle_deg : float
            phi, deg, in [0, 180].
        base_pair_angle_deg : float
            theta, deg, in [0, 180].
        height : float
            H, m (> 0).

        Returns
        -------
        Hexapod

        Notes
        -----
        Pair centres at c_j = 0, 120, 240 deg. Payload joints at radius R_P and angles
        c_j -/+ phi/2 in {P}; base joints at radius R_B and angles c_j -/+ theta/2 in
        {B}; the +phi/2 joint connects to the +theta/2 joint and the -phi/2 joint to the
        -theta/2 joint. Joint order: for each pair j, first the -half-angle joint, then
        the +half-angle joint.
        """
        rp = positive("payload_radius", payload_radius)
        rb = positive("base_radius", base_radius)
        h = positive("height", height)
        phi_deg = finite("payload_pair_angle_deg", payload_pair_angle_deg)
        theta_deg = finite("base_pair_angle_deg", base_pair_angle_deg)
        for name, val in (
            ("payload_pair_angle_deg", phi_deg),
            ("base_pair_angle_deg", theta_deg),
        ):
            if not 0.0 <= val <= 180.0:
                raise GeometryError(name, val, "an angle in [0, 180] deg")
        params = SymmetricParameters(rp, rb, phi_deg, theta_deg, h)
        if rp == rb and phi_deg == theta_deg:
            raise GeometryError(
                "base_pair_angle_deg",
                theta_deg,
                "an angle different from payload_pair_angle_deg when payload_radius == "
                "base_radius (theta = phi gives vertical struts: a singular platform)",
            )
        p, b = symmetric_joints(rp, rb, math.radians(phi_deg), math.radians(theta_deg))
        return cls(p, b, h, params)

    @classmethod
    def cubic(cls, radius: float | None = None, *, edge: float | None = None) -> Hexapod:
        """The cubic hexapod: six struts along the edges of a cube, mutually orthogonal.

        Give either the joint radius or the cube edge.

        Parameters
        ----------
        radius : float, optional
            R_P = R_B, the joint circle radius, m.
        edge : float, optional
            The cube edge (= strut length), m.

        Returns
        -------
        Hexapod
            The symmetric hexapod with phi = 0, theta = 120 deg, R_P = R_B = R and
            H = R / sqrt(2); the strut length is L = R sqrt(3/2).

        Notes
        -----
        With phi = 0 and theta = 120 deg, D^2 = 2 R^2 (1 - cos 60 deg) = R^2 and
        L^2 = D^2 + H^2; orthogonality of the struts needs H = R/sqrt(2), so
        L = R sqrt(3/2) and R = edge sqrt(2/3). Table 4 of the note lists this design
        with R = 0.178 m and H = 0.1259 m.
        """
        if (radius is None) == (edge is None):
            raise InputError("radius/edge", (radius, edge), "exactly one of radius or edge")
        if radius is None:
            r = positive("edge", edge) * math.sqrt(2.0 / 3.0)
        else:
            r = positive("radius", radius)
        return cls.symmetric(r, r, 0.0, 120.0, r / math.sqrt(2.0))

    @classmethod
    def from_joints(
        cls, payload_joints: ArrayLike, base_joints: ArrayLike, height: float
    ) -> Hexapod:
        """A general hexapod from explicit joint coordinates.

        Parameters
        ----------
        payload_joints : (6, 3) array_like
            Payload joints in {P}, m.
        base_joints : (6, 3) array_like
            Base joints in {B}, m.
        height : float
            Nominal z of O_P in {B}, m.
        """
        return cls(
            finite_array("payload_joints", payload_joints, (6, 3)),
            finite_array("base_joints", base_joints, (6, 3)),
            finite("height", height, unit="m"),
        )

    # ------------------------------------------------------------------ kinematics
    @property
    def nominal_pose(self) -> Array:
        """The nominal pose [0, 0, H, 0, 0, 0]: (6,) ndarray, m and rad."""
        return np.array([0.0, 0.0, self.height, 0.0, 0.0, 0.0])

    def _pose(self, pose: ArrayLike | None) -> tuple[Array, Array]:
        q = (
            self.nominal_pose
            if pose is None
            else finite_array("pose", pose, (6,), accepted=POSE_ACCEPTED)
        )
        return q[:3], rotation_matrix(q[3], q[4], q[5])

    def strut_vectors(self, pose: ArrayLike | None = None) -> Array:
        """Strut vectors from base joint to payload joint, in {B}.

        Parameters
        ----------
        pose : (6,) array_like, optional
            [tx, ty, tz, gamma, beta, alpha] (m, rad); the nominal pose by default.

        Returns
        -------
        (6, 3) ndarray, m
        """
        t, R = self._pose(pose)
        return t + self.payload_joints @ R.T - self.base_joints

    def strut_lengths(self, pose: ArrayLike | None = None) -> Array:
        """Strut lengths, (6,) ndarray, m."""
        return np.linalg.norm(self.strut_vectors(pose), axis=1)

    def unit_vectors(self, pose: ArrayLike | None = None) -> Array:
        """Strut unit vectors u_i (base to payload) in {B}, (6, 3) ndarray."""
        s = self.strut_vectors(pose)
        return s / np.linalg.norm(s, axis=1, keepdims=True)

    def jacobian(
        self, pose: ArrayLike | None = None, reference_point: ArrayLike | None = None
    ) -> Array:
        """The Jacobian mapping the payload twist to strut elongation rates.

        Row i is ``[u_i^T, (r_i x u_i)^T]`` with ``r_i`` the vector from the reference
        point to payload joint i, in {B} (docs/theory.md, sections 2-3).

        Parameters
        ----------
        pose : (6,) array_like, optional
            The pose (m, rad); nominal by default.
        reference_point : (3,) array_like, optional
            The point whose velocity the twist carries, given in {P} (body-fixed), m;
            O_P by default.

        Returns
        -------
        (6, 6) ndarray
            Columns in DOF order [x, y, z, rx, ry, rz]; translational columns
            dimensionless, rotational ones in m/rad.
        """
        _, R = self._pose(pose)
        u = self.unit_vectors(pose)
        arm = self.payload_joints @ R.T
        if reference_point is not None:
            arm = arm - R @ finite_array("reference_point", reference_point, (3,))
        return strut_jacobian(u, arm)


def symmetric_joints(
    payload_radius: ArrayLike, base_radius: ArrayLike, phi: ArrayLike, theta: ArrayLike
) -> tuple[Array, Array]:
    """Joint coordinates of symmetric 6-6 hexapods with mirror pairing, batched.

    Parameters
    ----------
    payload_radius, base_radius : float or (...) array_like
        R_P and R_B, m.
    phi, theta : float or (...) array_like
        Payload and base pair angles, rad. All four broadcast to the batch shape ``...``.

    Returns
    -------
    payload_joints, base_joints : (..., 6, 3) ndarray
        In {P} and {B} respectively, both at z = 0, m ((6, 3) for scalar arguments).
        Joint order of :meth:`Hexapod.symmetric` (docs/theory.md, section 1).
    """
    rp, rb, ph, th = (
        np.asarray(a, float)[..., None] for a in (payload_radius, base_radius, phi, theta)
    )
    centres = np.repeat(np.radians([0.0, 120.0, 240.0]), 2)
    sign = np.tile([-1.0, 1.0], 3)
    return _circle_joints(rp, centres + sign * ph / 2), _circle_joints(rb, centres + sign * th / 2)


def _circle_joints(radius: Array, angles: Array) -> Array:
    """Points at z = 0 on a circle: (..., 6, 3) from radius (..., 1) and angles (..., 6)."""
    r, a = np.broadcast_arrays(radius, angles)
    return np.stack([r * np.cos(a), r * np.sin(a), np.zeros_like(a)], axis=-1)


def strut_jacobian(unit_vectors: ArrayLike, arms: ArrayLike) -> Array:
    """Jacobian rows ``[u_i^T, (r_i x u_i)^T]`` of the struts, batched.

    Parameters
    ----------
    unit_vectors : (..., 6, 3) array_like
        Strut unit vectors u_i in {B}.
    arms : (..., 6, 3) array_like
        r_i, the payload joints relative to the reference point, in {B}, m.

    Returns
    -------
    (..., 6, 6) ndarray
        Translational columns dimensionless, rotational ones in m/rad (docs/theory.md,
        sections 2-3).
    """
    u = np.asarray(unit_vectors, float)
    return np.concatenate([u, np.cross(np.asarray(arms, float), u)], axis=-1)


def nominal_jacobian(payload_joints: ArrayLike, base_joints: ArrayLike, height: ArrayLike) -> Array:
    """The Jacobian at the nominal pose, about O_P, of many hexapods at once.

    Parameters
    ----------
    payload_joints : (..., 6, 3) array_like
        In {P}, m.
    base_joints : (..., 6, 3) array_like
        In {B}, m.
    height : float or (...) array_like
        H, m (O_P at (0, 0, H) in {B}, no rotation).

    Returns
    -------
    (..., 6, 6) ndarray
        As :meth:`Hexapod.jacobian` with the default arguments, for each hexapod.
    """
    p = np.asarray(payload_joints, float)
    s = p - np.asarray(base_joints, float)
    s[..., 2] += np.asarray(height, float)[..., None]
    return strut_jacobian(s / np.linalg.norm(s, axis=-1, keepdims=True), p)
