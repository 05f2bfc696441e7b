r"""What :mod:`handctrl.sim` takes and returns: the initial disturbance and the recorded response.

A :class:`Disturbance` displaces the object from its nominal pose (p = 0, R = I, the object frame
at rest is the world frame): a translation Δx of O and a rotation :math:`R = \exp(\Omega(\theta k))`
about O (:func:`handctrl.theory.spatial.rotation_matrix`, Rodrigues' formula), with initial
velocities. A :class:`Trajectory` holds the simulated poses, twists, contact forces
:math:`f_i + \Delta f_i` (eq. 61) and their rotated-cone margins (eq. 75), with the first
:class:`SlipEvent` of each contact.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from handctrl._validation import FloatArray, as_vector3, read_only
from handctrl.theory.spatial import rotation_matrix

__all__ = ["Disturbance", "SlipEvent", "Trajectory"]


@dataclass(frozen=True, eq=False)
class Disturbance:
    r"""An initial disturbance of the object from its nominal pose (world frame, about O).

    Attributes
    ----------
    translation
        Displacement Δx of O (3,) [m].
    rotation
        Rotation vector θk (3,) [rad]: the object starts rotated by R = exp(Ω(θk)) about O.
    velocity
        Velocity of O (3,) [m/s].
    angular_velocity
        Angular velocity (3,) [rad/s], world frame.

    A disturbance is a value: equal (and hashed alike) when its four vectors are equal. The
    vectors are stored read-only, so that a disturbance shared by several runs cannot be changed
    under them; ``np.array(d.rotation)`` is a writable copy (scipy 1.17's ``Rotation.from_rotvec``
    rejects read-only buffers, a scipy regression fixed upstream; :attr:`rotation_matrix` gives
    R without scipy).
    """

    translation: FloatArray = field(default_factory=lambda: np.zeros(3))
    rotation: FloatArray = field(default_factory=lambda: np.zeros(3))
    velocity: FloatArray = field(default_factory=lambda: np.zeros(3))
    angular_velocity: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        for name in ("translation", "rotation", "velocity", "angular_velocity"):
            object.__setattr__(self, name, read_only(as_vector3(name, getattr(self, name))))

    def _key(self) -> tuple[tuple[float, ...], ...]:
        return tuple(
            tuple(getattr(self, name).tolist())
            for name in ("translation", "rotation", "velocity", "angular_velocity")
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Disturbance):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    @property
    def rotation_matrix(self) -> FloatArray:
        """The initial rotation R = exp(Ω(θk)) (3, 3) (Rodrigues' formula)."""
        out: FloatArray = rotation_matrix(self.rotation)
        return out

    @property
    def size(self) -> float:
        """|Δx| [m]."""
        return float(np.linalg.norm(self.translation))

    @property
    def angle(self) -> float:
        """|θ| [rad]."""
        return float(np.linalg.norm(self.rotation))


class SlipEvent(NamedTuple):
    """The first step at which a contact force left its (rotated) friction cone."""

    contact: int  #: contact index
    time: float  #: [s]
    step: int  #: integration step (0 = the initial state)
    margin: float  #: signed cone distance there [N] (< 0)


@dataclass(frozen=True, eq=False)
class Trajectory:
    r"""The simulated response (recorded every ``record_every`` steps, and the last step).

    Attributes
    ----------
    time
        (T,) [s].
    positions
        Position of O (T, 3) [m] (world = the object frame at rest).
    rotations
        Orientation R (T, 3, 3) (object → world).
    twists
        (T, 6): velocity of O and angular velocity, world frame [m/s, rad/s].
    contact_forces
        :math:`f_i + \Delta f_i` (T, n, 3) [N], world frame.
    cone_margins
        Signed distance of each contact force to its rotated cone (T, n) [N] (< 0: slipping).
    energy
        Kinetic + spring energy − work of the constant forces (T,) [J], 0 at rest (constant
        without damping when the external moment is zero).
    slips
        First slip of each contact that slipped, checked at **every** step, by time.
    min_margins
        Least cone margin of each contact over every step (n,) [N].
    points
        Contact points ρ_i (n, 3), object frame.
    dt, steps, record_every
        Step [s], number of steps asked for, recording interval.
    finite
        False if the state overflowed (e.g. dt too large for the stiffness: RK4 is stable for
        |λ| dt < 2.78); the run stopped at the last finite state.
    """

    time: FloatArray
    positions: FloatArray
    rotations: FloatArray
    twists: FloatArray
    contact_forces: FloatArray
    cone_margins: FloatArray
    energy: FloatArray
    slips: tuple[SlipEvent, ...]
    min_margins: FloatArray
    points: FloatArray
    dt: float
    steps: int
    record_every: int
    finite: bool

    @property
    def poses(self) -> FloatArray:
        """Homogeneous transforms object → world (T, 4, 4), for ``GraspViewer.animate``."""
        T = np.zeros((len(self.time), 4, 4))
        T[:, :3, :3] = self.rotations
        T[:, :3, 3] = self.positions
        T[:, 3, 3] = 1.0
        return T

    @property
    def contact_positions(self) -> FloatArray:
        """World positions of the material contact points (T, n, 3) [m]."""
        out: FloatArray = self.positions[:, None, :] + np.einsum(
            "tab,ib->tia", self.rotations, self.points
        )
        return out

    @property
    def deviation(self) -> FloatArray:
        """Largest contact displacement max_i |x_i − x_i0| (T,) [m] (what the fingers feel)."""
        out: FloatArray = np.linalg.norm(self.contact_positions - self.points, axis=2).max(axis=1)
        return out

    @property
    def max_deviation(self) -> float:
        """Largest contact displacement over the run [m]."""
        return float(self.deviation.max())

    @property
    def rotation_angles(self) -> FloatArray:
        """Rotation angle from the nominal pose (T,) [rad]."""
        c = 0.5 * (np.trace(self.rotations, axis1=1, axis2=2) - 1.0)
        out: FloatArray = np.arccos(np.clip(c, -1.0, 1.0))
        return out

    def growth(self, fraction: float = 0.1) -> float:
        """The largest deviation over the last ``fraction`` of the run / over the first ``fraction``."""
        d = self.deviation
        k = max(1, int(np.ceil(fraction * len(d))))
        first = float(d[:k].max())
        last = float(d[-k:].max())
        if first == 0.0:
            return 0.0 if last == 0.0 else float("inf")
        return last / first

    @property
    def slipped(self) -> bool:
        """Whether any contact left its friction cone at any step."""
        return bool(self.slips)

    @property
    def first_slip(self) -> SlipEvent | None:
        """The earliest slip, or None."""
        return self.slips[0] if self.slips else None

    @property
    def final_energy(self) -> float:
        """Energy at the end of the run [J]."""
        return float(self.energy[-1])

    @property
    def orthonormality_error(self) -> float:
        """The largest entry of |RᵀR − I| over the recorded samples."""
        E = np.einsum("tba,tbc->tac", self.rotations, self.rotations) - np.eye(3)
        return float(np.abs(E).max())
