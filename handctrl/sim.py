r"""Closed-loop check of the predictions: the grasped object as a rigid body under the fingers.

The object (mass m, inertia J about its centre of mass O, body frame) moves on SE(3) under

- the planned forces f_i, constant in the world (the fingers hold their force set-points), applied
  at the material contact points :math:`x_i = p + R\rho_i` (they turn with the object);
- the finger springs and dampers of eq. 61, anchored at the nominal contact positions
  :math:`x_{i0} = \rho_i`: :math:`\Delta f_i = -k_{pi}(x_i - x_{i0}) - k_{vi}\dot x_i` (scalar,
  (n,) or (n, 3, 3) gains, world frame). The fingers are controlled locally: no object pose is
  measured;
- the external wrench of the grasp (``grasp.wrench``, e.g. gravity from
  :meth:`~handctrl.Grasp.with_gravity`): its force acts at O and its moment, both constant in the
  world.

The world frame is the object frame at rest (the nominal pose is p = 0, R = I). Newton–Euler
with finite rotations is integrated by a Runge–Kutta–Munthe-Kaas scheme of order 4 (rotations by
exact exponentials on unit quaternions: R stays orthonormal to rounding), see
:mod:`handctrl._sim_kernel`; about 10 µs per 1 ms step (≈ 90× real time) for any number of
contacts with scalar gains. At every
step each contact force :math:`g_i = f_i + \Delta f_i` is checked against its rotated Coulomb cone,
normal :math:`R n_i` (eq. 75), by the signed distance of :func:`handctrl.geometry.cone_margin`;
the first slip of each contact is recorded. Contacts never actually slip or open in the model:
the check reports where the rigid-contact assumption of the theory would break.

The linearisation of this model about the nominal pose is eq. 62
(:func:`handctrl.linear_model.linear_model`).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from . import _sim_kernel as kernel
from ._validation import FloatArray, as_float_array, as_scalar, as_vector3
from .errors import GraspError
from .geometry import _cone_margin, _tangents_unchecked, skew
from .linear_model import LinearModel, SimInputs, _linear_model, resolve_inputs

__all__ = [
    "Disturbance",
    "SimulationReport",
    "SlipEvent",
    "Trajectory",
    "WorstTranslation",
    "contact_forces",
    "rotation_matrix",
    "run_simulation_report",
    "simulate",
    "worst_translation",
]

_CHUNK = 4096  # steps integrated between two vectorised cone checks
_OVERFLOW = 1e100  # a state entry beyond this counts as overflowed (its square stays finite)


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
    """

    translation: FloatArray = field(default_factory=lambda: np.zeros(3))
    rotation: FloatArray = field(default_factory=lambda: np.zeros(3))
    velocity: FloatArray = field(default_factory=lambda: np.zeros(3))
    angular_velocity: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        for name in ("translation", "rotation", "velocity", "angular_velocity"):
            v = np.array(as_vector3(name, getattr(self, name)), dtype=np.float64)
            v.setflags(write=False)
            object.__setattr__(self, name, v)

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


def rotation_matrix(rotation_vector: Any) -> FloatArray:
    r"""exp(Ω(θ)) for a rotation vector θ (3,) [rad] (Rodrigues' formula)."""
    s = as_vector3("rotation_vector", rotation_vector)
    R = kernel.expmul(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, *s.tolist())
    return np.array(R).reshape(3, 3)


class _Model:
    """Constants of one simulation (body frame along the principal axes of inertia)."""

    def __init__(self, inp: SimInputs, gravity: Any) -> None:
        g = inp.grasp
        self.inp = inp
        self.n = g.n
        if gravity is True:
            wrench = np.asarray(g.wrench, dtype=np.float64)
        elif gravity is False or gravity is None:
            wrench = np.zeros(6)
        else:
            wrench = as_float_array("gravity", gravity)
            if wrench.shape != (6,):
                raise GraspError(
                    "gravity: expected True (the grasp's wrench), False or a (6,) "
                    "wrench [force, moment]",
                    argument="gravity",
                    expected="bool or (6,)",
                    received=f"shape {wrench.shape}",
                )
        self.wrench = wrench
        lam, Q = np.linalg.eigh(inp.inertia)
        if np.linalg.det(Q) < 0:
            Q[:, 0] = -Q[:, 0]
        self.Q, self.J = Q, lam  # principal axes (columns, object frame), moments [kg·m²]
        self.rho = g.points @ Q  # ρ_i in body coordinates (n, 3)
        self.normals = g.normals @ Q
        self.anchors = np.array(g.points)  # nominal world positions x_i0 = ρ_i
        self.f = inp.forces
        self.kp, self.kv = inp.kp, inp.kv
        self.mu = g.mu
        self.force_scale = max(float(np.abs(self.f).max()), 1e-300)
        if inp.matrix_gains:
            self.rhs = kernel.make_rhs_matrix(
                self.f.tolist(),
                self.rho.tolist(),
                self.anchors.tolist(),
                self.kp.tolist(),
                self.kv.tolist(),
                wrench[:3].tolist(),
                1.0 / inp.mass,
                lam.tolist(),
                wrench[3:].tolist(),
            )
        else:
            k, c, r = self.kp, self.kv, self.rho
            F0 = self.f.sum(axis=0) + wrench[:3] + k @ self.anchors
            A = r.T @ (self.f + k[:, None] * self.anchors)
            Om = skew(r)
            Jc = np.einsum("i,iab,iac->bc", c, Om, Om)
            self.rhs = kernel.make_rhs_scalar(
                F0.tolist(),
                A.tolist(),
                (k @ r).tolist(),
                (c @ r).tolist(),
                Jc.tolist(),
                float(k.sum()),
                float(c.sum()),
                1.0 / inp.mass,
                lam.tolist(),
                wrench[3:].tolist(),
            )

    def initial_state(self, d: Disturbance) -> list[float]:
        Rb = rotation_matrix(d.rotation) @ self.Q  # body (principal) → world
        w_body = Rb.T @ d.angular_velocity
        return [
            *d.translation.tolist(),
            *kernel.matrix_to_quat(Rb).tolist(),
            *d.velocity.tolist(),
            *w_body.tolist(),
        ]

    def contacts(
        self, p: FloatArray, Rb: FloatArray, v: FloatArray, w: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Contact forces (m, n, 3), cone margins (m, n) and displacements (m, n, 3) at positions
        p (m, 3), body rotations Rb (m, 3, 3), velocities v (m, 3), body angular velocities w."""
        lever = np.einsum("mab,ib->mia", Rb, self.rho)
        disp = p[:, None, :] + lever - self.anchors
        omega = np.einsum("mab,mb->ma", Rb, w)
        xdot = v[:, None, :] + np.cross(omega[:, None, :], lever)
        if self.inp.matrix_gains:
            F = (
                self.f
                - np.einsum("iab,mib->mia", self.kp, disp)
                - np.einsum("iab,mib->mia", self.kv, xdot)
            )
        else:
            F = self.f - self.kp[:, None] * disp - self.kv[:, None] * xdot
        normals = np.einsum("mab,ib->mia", Rb, self.normals)
        return F, _cone_margin(F, normals, self.mu), disp

    def energy(self, S: FloatArray, disp: FloatArray) -> FloatArray:
        r"""Kinetic + spring energy − work of the constant forces, from the nominal pose [J]."""
        v, w = S[:, 7:10], S[:, 10:13]
        kin = 0.5 * self.inp.mass * np.einsum("ma,ma->m", v, v) + 0.5 * (w * w) @ self.J
        if self.inp.matrix_gains:
            spring = 0.5 * np.einsum("mia,iab,mib->m", disp, self.kp, disp)
        else:
            spring = 0.5 * np.einsum("mia,mia,i->m", disp, disp, self.kp)
        work = np.einsum("mia,ia->m", disp, self.f) + S[:, 0:3] @ self.wrench[:3]
        out: FloatArray = kin + spring - work
        return out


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
        """max deviation over the last ``fraction`` of the run / over the first ``fraction``."""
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
        """max over the recorded samples of |RᵀR − I| (largest entry)."""
        E = np.einsum("tba,tbc->tac", self.rotations, self.rotations) - np.eye(3)
        return float(np.abs(E).max())


def simulate(
    plan_or_grasp: Any,
    disturbance: Disturbance | None = None,
    duration: float = 1.0,
    dt: float = 1e-3,
    *,
    forces: Any = None,
    kp: Any = None,
    kv: Any = None,
    gravity: Any = True,
    record_every: int = 1,
    mass: Any = None,
    inertia: Any = None,
    slip_tol: float = 1e-9,
) -> Trajectory:
    r"""Simulate the grasped object after an initial disturbance (module doc).

    Parameters
    ----------
    plan_or_grasp
        A ``GraspPlan`` (forces and gains), a :class:`~handctrl.ForcePlan` or a
        :class:`~handctrl.Grasp` (see :func:`handctrl.linear_model.resolve_inputs`).
    disturbance
        The initial :class:`Disturbance` (default: none).
    duration, dt
        Simulated time and step [s]; ``round(duration / dt)`` steps.
    forces, kp, kv
        Override the plan's forces (n, 3) [N] and gains: scalar, (n,) or (n, 3, 3) [N/m],
        [N·s/m] (kv defaults to 0 without a plan).
    gravity
        The external wrench: ``True`` the grasp's (``grasp.wrench``), ``False`` none, or a (6,)
        [force, moment] array; force at O and moment constant in the world.
    record_every
        Keep every k-th step in the trajectory (the cone check still runs at every step).
    mass, inertia
        Override the grasp's rigid-body data [kg], (3, 3) [kg·m²] (object frame).
    slip_tol
        A contact slips when its margin < −slip_tol·max|f_i|.
    """
    inp = resolve_inputs(plan_or_grasp, forces=forces, kp=kp, kv=kv, mass=mass, inertia=inertia)
    model = _Model(inp, gravity)
    return _run(
        model,
        Disturbance() if disturbance is None else disturbance,
        duration,
        dt,
        record_every,
        slip_tol,
    )


def _run(
    model: _Model,
    disturbance: Disturbance,
    duration: float,
    dt: float,
    record_every: int,
    slip_tol: float,
) -> Trajectory:
    if not isinstance(disturbance, Disturbance):
        raise GraspError(
            "disturbance: expected a handctrl.sim.Disturbance",
            argument="disturbance",
            expected="Disturbance",
            received=type(disturbance).__name__,
        )
    dt = as_scalar("dt", dt, minimum=0.0, strict=True)
    duration = as_scalar("duration", duration, minimum=0.0, strict=True)
    steps = round(duration / dt)
    if steps < 1:
        raise GraspError(
            f"duration: expected at least one step of dt = {dt:g} s, got {duration:g}",
            argument="duration",
            expected=">= dt",
            received=f"{duration:g}",
        )
    if not isinstance(record_every, (int, np.integer)) or record_every < 1:
        raise GraspError(
            f"record_every: expected an integer >= 1, got {record_every!r}",
            argument="record_every",
            expected="integer >= 1",
            received=repr(record_every),
        )
    slip_tol = as_scalar("slip_tol", slip_tol, minimum=0.0)
    threshold = -slip_tol * model.force_scale
    state = model.initial_state(disturbance)
    n = model.n
    slipped: dict[int, SlipEvent] = {}
    min_margins = np.full(n, np.inf)
    kept: list[tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]] = []
    done, finite = 0, True
    buf: list[float] = list(state)
    start = 0  # step index of the first row of buf
    while True:
        m = min(_CHUNK, steps - done)
        try:
            state = kernel.integrate(model.rhs, state, dt, m, buf)
        except (ValueError, OverflowError):  # e.g. sin(inf): the state overflowed
            finite = False
        done += m
        S = np.array(buf).reshape(-1, 13)
        ok = (np.abs(S) < _OVERFLOW).all(axis=1)  # also False for nan
        if not ok.all():
            S = S[: int(np.argmin(ok))]
            finite = False
        if len(S) == 0:
            break
        idx = np.arange(start, start + len(S))
        F, margins, disp = model.contacts(
            S[:, 0:3], kernel.quat_to_matrix(S[:, 3:7]), S[:, 7:10], S[:, 10:13]
        )
        min_margins = np.minimum(min_margins, margins.min(axis=0))
        bad = margins < threshold
        for i in np.flatnonzero(bad.any(axis=0)):
            if int(i) not in slipped:
                r = int(np.argmax(bad[:, i]))
                slipped[int(i)] = SlipEvent(
                    int(i), float(idx[r] * dt), int(idx[r]), float(margins[r, i])
                )
        keep = (idx % record_every == 0) | (idx == steps)
        if not finite:
            keep[-1] = True  # the last finite state
        kept.append(
            (idx[keep] * dt, S[keep], F[keep], margins[keep], model.energy(S[keep], disp[keep]))
        )
        if done >= steps or not finite:
            break
        start += len(S)
        buf = []
    t = np.concatenate([k[0] for k in kept])
    S = np.concatenate([k[1] for k in kept])
    Rb = kernel.quat_to_matrix(S[:, 3:7])
    R = Rb @ model.Q.T
    omega = np.einsum("tab,tb->ta", Rb, S[:, 10:13])
    return Trajectory(
        time=t,
        positions=S[:, 0:3].copy(),
        rotations=R,
        twists=np.concatenate([S[:, 7:10], omega], axis=1),
        contact_forces=np.concatenate([k[2] for k in kept]),
        cone_margins=np.concatenate([k[3] for k in kept]),
        energy=np.concatenate([k[4] for k in kept]),
        slips=tuple(sorted(slipped.values(), key=lambda e: (e.step, e.contact))),
        min_margins=min_margins,
        points=np.array(model.inp.grasp.points),
        dt=dt,
        steps=steps,
        record_every=int(record_every),
        finite=finite,
    )


def contact_forces(
    plan_or_grasp: Any,
    positions: Any,
    rotations: Any,
    velocities: Any = None,
    angular_velocities: Any = None,
    *,
    forces: Any = None,
    kp: Any = None,
    kv: Any = None,
) -> tuple[FloatArray, FloatArray]:
    r"""Contact forces :math:`f_i - K_i\Delta x_i - D_i\dot x_i` (T, n, 3) [N] and their
    rotated-cone margins (T, n) [N] (eq. 75) for object poses p (T, 3) [m], R (T, 3, 3) and
    optional velocities (T, 3) [m/s] and world angular velocities (T, 3) [rad/s] (vectorised)."""
    inp = resolve_inputs(plan_or_grasp, forces=forces, kp=kp, kv=kv, mass=1.0, inertia=np.eye(3))
    model = _Model(inp, False)
    p = as_float_array("positions", positions).reshape(-1, 3)
    R = as_float_array("rotations", rotations).reshape(-1, 3, 3)
    if len(p) != len(R):
        raise GraspError(
            "rotations: expected one rotation per position",
            argument="rotations",
            expected=f"({len(p)}, 3, 3)",
            received=f"{len(R)} rotations",
        )
    v = (
        np.zeros_like(p)
        if velocities is None
        else as_float_array("velocities", velocities).reshape(len(p), 3)
    )
    om = (
        np.zeros_like(p)
        if angular_velocities is None
        else as_float_array("angular_velocities", angular_velocities).reshape(len(p), 3)
    )
    Rb = R @ model.Q
    w = np.einsum("tba,tb->ta", Rb, om)
    F, margins, _ = model.contacts(p, Rb, v, w)
    return F, margins


class WorstTranslation(NamedTuple):
    """The smallest initial translation that puts a contact on its cone surface (at rest)."""

    direction: FloatArray  #: unit direction (3,)
    size: float  #: [m]
    contact: int  #: the contact that reaches its cone surface first
    per_contact: FloatArray  #: (n,) size per contact along its own worst direction [m]


def worst_translation(
    plan_or_grasp: Any, *, forces: Any = None, kp: Any = None
) -> WorstTranslation:
    r"""The translation of least size that brings a contact force to its cone surface at t = 0.

    The nearest point of the cone surface to :math:`f_i` lies along the outward normal of the
    lateral surface :math:`\nu_i = (\hat t_i - \mu_i n_i)/\sqrt{1+\mu_i^2}` (:math:`\hat t_i` the
    direction of the tangential force), at the distance :math:`m_i = (\mu_i f_n - |f_t|)/
    \sqrt{1+\mu_i^2}`. A translation d·u changes the force by :math:`-K_i d u`, so the worst
    direction is :math:`u = -K_i\nu_i/|K_i\nu_i|` and the size :math:`d_i = m_i/|K_i\nu_i|`
    (scalar gains: :math:`m_i/k_{pi}`, the exact translational limit of §7).
    """
    inp = resolve_inputs(plan_or_grasp, forces=forces, kp=kp, kv=0.0, mass=1.0, inertia=np.eye(3))
    g, f = inp.grasp, inp.forces
    nrm, mu = g.normals, g.mu
    fn = np.einsum("ij,ij->i", f, nrm)
    ft = f - fn[:, None] * nrm
    size_t = np.linalg.norm(ft, axis=1)
    t1, _ = _tangents_unchecked(nrm)
    that = np.where(
        size_t[:, None] > 1e-12 * np.abs(f).max(), ft / np.maximum(size_t, 1e-300)[:, None], t1
    )
    root = np.sqrt(1.0 + mu * mu)
    nu = (that - mu[:, None] * nrm) / root[:, None]
    margin = _cone_margin(f, nrm, mu)
    Knu = np.einsum("iab,ib->ia", inp.kp, nu) if inp.matrix_gains else inp.kp[:, None] * nu
    strength = np.linalg.norm(Knu, axis=1)
    with np.errstate(divide="ignore"):
        sizes = np.where(strength > 0, np.maximum(margin, 0.0) / strength, np.inf)
    i = int(np.argmin(sizes))
    u = -Knu[i] / strength[i] if strength[i] > 0 else -nu[i]
    return WorstTranslation(u, float(sizes[i]), i, sizes)


@dataclass(frozen=True, eq=False)
class SimulationReport:
    """Prediction (eq. 62) vs. simulation for one disturbance: what ``handctrl simulate`` prints.

    ``outcome`` is ``"diverged"`` (deviation over the last 10 % of the run > 2 × over the first
    10 %, or overflow), ``"converged"`` (< 0.5 ×), ``"at rest"`` (no deviation at all) or
    ``"bounded"``.
    """

    outcome: str
    growth: float
    initial_deviation: float  #: [m]
    max_deviation: float  #: [m]
    final_deviation: float  #: [m]
    first_slip: SlipEvent | None
    slipped_contacts: tuple[int, ...]
    verdict: str  #: linear model: "stable" / "unstable" / "marginal"
    growth_rate: float  #: [1/s] largest Re λ of eq. 62
    agrees: bool  #: the linear verdict and the simulated outcome agree
    duration: float  #: [s]
    dt: float  #: [s]
    realtime_factor: float  #: simulated seconds per wall second
    orthonormality_error: float
    disturbance: Disturbance
    trajectory: Trajectory
    linear: LinearModel

    def lines(self) -> list[str]:
        """Human-readable lines."""
        slip = (
            "none"
            if self.first_slip is None
            else (
                f"contact {self.first_slip.contact} at t = {self.first_slip.time:.4g} s "
                f"(margin {self.first_slip.margin:.3g} N)"
            )
        )
        return [
            f"linear model (eq. 62): {self.verdict} (largest Re λ = {self.growth_rate:.4g} 1/s)",
            f"simulation: {self.outcome} over {self.duration:.3g} s (dt = {self.dt:g} s, "
            f"{self.realtime_factor:.0f}× real time); contact displacement "
            f"{self.initial_deviation:.3g} → max {self.max_deviation:.3g} → final "
            f"{self.final_deviation:.3g} m (growth {self.growth:.3g}×)",
            f"first slip: {slip}",
            f"prediction and simulation {'agree' if self.agrees else 'DISAGREE'}",
        ]

    def __str__(self) -> str:
        return "\n".join(self.lines())


def _default_disturbance(plan: Any, inp: SimInputs, lin: LinearModel) -> Disturbance:
    gains = getattr(plan, "gains", None)
    reach = float(np.linalg.norm(inp.grasp.points, axis=1).max())
    d = float(getattr(gains, "disturbance", 0.0) or 0.0) or 0.01 * reach
    theta = float(getattr(gains, "rotation", 0.0) or 0.0) or 0.01
    wt = worst_translation(inp.grasp, forces=inp.forces, kp=inp.kp)
    axis = lin.unstable_direction[3:]
    axis = axis / np.linalg.norm(axis) if np.linalg.norm(axis) > 1e-6 else np.array([0, 0, 1.0])
    return Disturbance(translation=d * wt.direction, rotation=theta * axis)


def run_simulation_report(
    plan_or_grasp: Any,
    disturbance: Disturbance | None = None,
    duration: float | None = None,
    dt: float = 1e-3,
    *,
    forces: Any = None,
    kp: Any = None,
    kv: Any = None,
    gravity: Any = True,
    record_every: int = 10,
) -> SimulationReport:
    r"""Simulate a plan and compare with its linear model (for ``handctrl simulate CONFIG``).

    Defaults: the disturbance is the plan's design disturbance (``gains.disturbance`` along the
    worst translation direction and ``gains.rotation`` about the weakest stiffness axis; 1 % of
    the grasp's reach and 0.01 rad when the plan has none); the duration is eight time
    constants of the slowest mode of eq. 62, within [1, 60] s.
    """
    inp = resolve_inputs(plan_or_grasp, forces=forces, kp=kp, kv=kv)
    lin = _linear_model(inp, 1e-9)
    if disturbance is None:
        disturbance = _default_disturbance(plan_or_grasp, inp, lin)
    if duration is None:
        duration = float(np.clip(8.0 * lin.time_constant, 1.0, 60.0))
    model = _Model(inp, gravity)
    t0 = _time.perf_counter()
    traj = _run(model, disturbance, duration, dt, record_every, 1e-9)
    wall = _time.perf_counter() - t0
    dev = traj.deviation
    growth = traj.growth()
    if not traj.finite or growth > 2.0:
        outcome = "diverged"
    elif float(dev.max()) == 0.0:
        outcome = "at rest"
    elif growth < 0.5:
        outcome = "converged"
    else:
        outcome = "bounded"
    agrees = {
        "stable": ("converged", "at rest"),
        "unstable": ("diverged",),
        "marginal": ("bounded", "at rest"),
    }[lin.verdict]
    return SimulationReport(
        outcome=outcome,
        growth=growth,
        initial_deviation=float(dev[0]),
        max_deviation=float(dev.max()),
        final_deviation=float(dev[-1]),
        first_slip=traj.first_slip,
        slipped_contacts=tuple(e.contact for e in traj.slips),
        verdict=lin.verdict,
        growth_rate=lin.growth_rate,
        agrees=outcome in agrees,
        duration=float(traj.time[-1]),
        dt=dt,
        realtime_factor=traj.time[-1] / max(wall, 1e-12),
        orthonormality_error=traj.orthonormality_error,
        disturbance=disturbance,
        trajectory=traj,
        linear=lin,
    )
