r"""The grasped object as a rigid body under the fingers: :func:`simulate` and :func:`contact_forces`.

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

The world frame is the object frame at rest (the nominal pose is p = 0, R = I). Planar problems
(``planar`` of the inputs, §5 of the paper) move in the plane z = 0 only: translation along x, y
and rotation about z (:func:`handctrl.sim.forces.planar_rhs`); their disturbances must lie in
the plane. Newton–Euler
with finite rotations is integrated by a Runge–Kutta–Munthe-Kaas scheme of order 4 (rotations by
exact exponentials on unit quaternions: R stays orthonormal to rounding), see
:mod:`handctrl.sim.integrator`, with the right-hand sides of :mod:`handctrl.sim.forces`; about
10 µs per 1 ms step (≈ 90× real time) for any number of contacts with scalar gains. At every
step each contact force :math:`g_i = f_i + \Delta f_i` is checked against its rotated Coulomb cone,
normal :math:`R n_i` (eq. 75), by the signed distance of
:func:`handctrl.theory.friction.cone_distance`; the first slip of each contact is recorded.
Contacts never actually slip or open in the model: the check reports where the rigid-contact
assumption of the theory would break.

:class:`ObjectModel` holds the constants of one simulation in the body frame of the principal axes
of inertia; the linearisation of this model about the nominal pose is eq. 62
(:func:`handctrl.sim.linear_model`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handctrl._validation import (
    FloatArray,
    as_choice,
    as_float_array,
    as_int,
    as_scalar,
    as_wrench,
)
from handctrl.errors import GraspError
from handctrl.sim.compiled import BACKENDS, integrate_compiled, use_compiled
from handctrl.sim.forces import Rhs, matrix_gain_rhs, planar_rhs, scalar_gain_rhs
from handctrl.sim.inputs import SimInputs, resolve_inputs
from handctrl.sim.integrator import STATE_SIZE, integrate
from handctrl.sim.trajectory import Disturbance, SlipEvent, Trajectory
from handctrl.theory.friction import cone_distance, normal_parts
from handctrl.theory.spatial import matrix_to_quaternion, quaternion_to_matrix, rotation_matrix

__all__ = ["MAX_SAMPLES", "MAX_STEPS", "ObjectModel", "contact_forces", "simulate", "step_count"]

_CHUNK = 4096  # steps integrated between two vectorised cone checks
#: The most integration steps one simulation may take (duration / dt); beyond: GraspError.
MAX_STEPS = 10_000_000
#: The most samples one trajectory may record (steps / record_every); beyond: GraspError.
MAX_SAMPLES = 2_000_000
_OVERFLOW = 1e100  # a state entry beyond this counts as overflowed (its square stays finite)


class ObjectModel:
    r"""The constants of one simulation, body frame along the principal axes of inertia.

    Parameters
    ----------
    inputs
        The grasp, forces and gains (:func:`~handctrl.sim.resolve_inputs`).
    gravity
        The external wrench: ``True`` the grasp's (``grasp.wrench``), ``False``/``None`` none,
        or a (6,) [force, moment] array [N, N·m].

    Attributes
    ----------
    Q, J
        The principal axes (columns, object frame, det +1) and moments (3,) [kg·m²]; for planar
        motion the object frame itself (Q = I) and the diagonal of the inertia (only J_zz acts).
    rho, normals
        ρ_i and n_i in body (principal) coordinates (n, 3).
    anchors
        The nominal world positions of the contacts :math:`x_{i0} = \rho_i` (n, 3) [m].
    rhs
        The right-hand side of Newton–Euler (:class:`~handctrl.sim.forces.Rhs`).
    """

    def __init__(self, inputs: SimInputs, gravity: Any = True) -> None:
        g = inputs.grasp
        self.inputs = inputs
        self.n = g.n
        if gravity is True:
            wrench = np.asarray(g.wrench, dtype=np.float64)
        elif gravity is False or gravity is None:
            wrench = np.zeros(6)
        else:
            wrench = as_wrench("gravity", gravity)
        self.wrench = wrench
        self.planar = inputs.planar
        if self.planar:  # body frame = object frame, so that body z = world z
            Q, lam = np.eye(3), np.diag(inputs.inertia).copy()
        else:
            lam, Q = np.linalg.eigh(inputs.inertia)
            if np.linalg.det(Q) < 0:
                Q[:, 0] = -Q[:, 0]
        self.Q, self.J = Q, lam
        self.rho = g.points @ Q
        self.normals = g.normals @ Q
        self.anchors = np.array(g.points)
        self.forces = inputs.forces
        self.force_scale = max(float(np.abs(self.forces).max()), 1e-300)
        build = matrix_gain_rhs if inputs.matrix_gains else scalar_gain_rhs
        self.rhs: Rhs = build(
            self.forces, self.rho, self.anchors, inputs.kp, inputs.kv, wrench, inputs.mass, lam
        )
        eye = np.eye(3)
        self.K = inputs.kp if inputs.matrix_gains else inputs.kp[:, None, None] * eye
        self.D = inputs.kv if inputs.matrix_gains else inputs.kv[:, None, None] * eye
        self.B = self.forces + np.einsum("iab,ib->ia", self.K, self.anchors)  # f_i + K_i a_i
        if self.planar:
            self.rhs = planar_rhs(self.rhs)

    def initial_state(self, disturbance: Disturbance) -> list[float]:
        """The integrator's state (:data:`~handctrl.sim.integrator.STATE_SIZE` floats) after
        ``disturbance``: p, the quaternion (x, y, z, w) of the body rotation, v, body w.
        A planar model takes in-plane disturbances only (GraspError otherwise).
        """
        if self.planar:
            _check_in_plane(disturbance)
        Rb = rotation_matrix(disturbance.rotation) @ self.Q  # body (principal) → world
        w_body = Rb.T @ disturbance.angular_velocity
        return [
            *disturbance.translation.tolist(),
            *matrix_to_quaternion(Rb).tolist(),
            *disturbance.velocity.tolist(),
            *w_body.tolist(),
        ]

    def contacts(
        self, p: FloatArray, Rb: FloatArray, v: FloatArray, w: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Contact forces (m, n, 3) [N], cone margins (m, n) [N] and displacements (m, n, 3) [m]
        at positions p (m, 3), body rotations Rb (m, 3, 3), velocities v (m, 3) and body angular
        velocities w (m, 3) (eqs. 61, 75).
        """
        inp = self.inputs
        lever = np.einsum("mab,ib->mia", Rb, self.rho)
        disp = p[:, None, :] + lever - self.anchors
        omega = np.einsum("mab,mb->ma", Rb, w)
        xdot = v[:, None, :] + np.cross(omega[:, None, :], lever)
        if inp.matrix_gains:
            F = (
                self.forces
                - np.einsum("iab,mib->mia", inp.kp, disp)
                - np.einsum("iab,mib->mia", inp.kv, xdot)
            )
        else:
            F = self.forces - inp.kp[:, None] * disp - inp.kv[:, None] * xdot
        normals = np.einsum("mab,ib->mia", Rb, self.normals)
        return F, cone_distance(*normal_parts(F, normals), inp.grasp.mu), disp

    def energy(self, S: FloatArray, disp: FloatArray) -> FloatArray:
        r"""Kinetic + spring energy − work of the constant forces, from the nominal pose [J], for
        states S (m, 13) and contact displacements (m, n, 3).
        """
        inp = self.inputs
        v, w = S[:, 7:10], S[:, 10:13]
        kin = 0.5 * inp.mass * np.einsum("ma,ma->m", v, v) + 0.5 * (w * w) @ self.J
        if inp.matrix_gains:
            spring = 0.5 * np.einsum("mia,iab,mib->m", disp, inp.kp, disp)
        else:
            spring = 0.5 * np.einsum("mia,mia,i->m", disp, disp, inp.kp)
        work = np.einsum("mia,ia->m", disp, self.forces) + S[:, 0:3] @ self.wrench[:3]
        out: FloatArray = kin + spring - work
        return out

    def simulate(
        self,
        disturbance: Disturbance,
        duration: float,
        dt: float,
        *,
        record_every: int = 1,
        slip_tol: float = 1e-9,
        backend: str = "auto",
    ) -> Trajectory:
        """Integrate from ``disturbance`` for ``round(duration / dt)`` steps (see
        :func:`simulate`), checking every step's contact forces against their cones.
        """
        if not isinstance(disturbance, Disturbance):
            raise GraspError(
                "disturbance", "a handctrl.sim.Disturbance", type(disturbance).__name__
            )
        dt = as_scalar("dt", dt, minimum=0.0, strict=True)
        duration = as_scalar("duration", duration, minimum=0.0, strict=True)
        steps = step_count(duration, dt)
        record_every = as_int("record_every", record_every, minimum=1)
        if steps // record_every + 1 > MAX_SAMPLES:
            raise GraspError(
                "record_every",
                f"at most {MAX_SAMPLES:,} recorded samples",
                f"{steps // record_every + 1:,} ({steps:,} steps, record_every = {record_every})",
                detail=f"{steps:,} steps recorded every {record_every} would keep "
                f"{steps // record_every + 1:,} samples, more than {MAX_SAMPLES:,}: record "
                f"every {-(-steps // (MAX_SAMPLES - 1))} steps or more",
            )
        slip_tol = as_scalar("slip_tol", slip_tol, minimum=0.0)
        compiled = use_compiled(as_choice("backend", backend, BACKENDS), steps)
        run = _Run(self, steps, dt, record_every, -slip_tol * self.force_scale, compiled)
        run.integrate(self.initial_state(disturbance))
        return run.trajectory()


def _check_in_plane(d: Disturbance) -> None:
    """GraspError unless the disturbance moves the object in the plane z = 0 only."""
    for name, value, out in (
        ("translation", d.translation, (2,)),
        ("rotation", d.rotation, (0, 1)),
        ("velocity", d.velocity, (2,)),
        ("angular_velocity", d.angular_velocity, (0, 1)),
    ):
        if np.any(value[list(out)] != 0.0):
            axes = "z" if out == (2,) else "x, y"
            raise GraspError(
                f"disturbance.{name}",
                f"no {axes} component for planar motion (x, y translation, rotation about z)",
                str(value.tolist()),
            )


def step_count(duration: float, dt: float) -> int:
    """``round(duration / dt)``: at least 1 and at most :data:`MAX_STEPS` (GraspError otherwise)."""
    ratio = duration / dt  # both validated finite and > 0; the ratio may still overflow to inf
    if not ratio <= MAX_STEPS + 0.5:
        raise GraspError(
            "dt",
            f"at most {MAX_STEPS:,} steps (duration / dt)",
            f"duration / dt = {duration:g} s / {dt:g} s = {ratio:.3g} steps",
        )
    steps = round(ratio)
    if steps < 1:
        raise GraspError("duration", f"at least one step of dt = {dt:g} s", f"{duration:g}")
    return steps


class _Run:
    """One integration: chunks of :data:`_CHUNK` steps, each checked and recorded at once."""

    def __init__(
        self,
        model: ObjectModel,
        steps: int,
        dt: float,
        record_every: int,
        threshold: float,
        compiled: bool,
    ) -> None:
        self.model, self.steps, self.dt, self.compiled = model, steps, dt, compiled
        self.record_every, self.threshold = record_every, threshold
        self.slipped: dict[int, SlipEvent] = {}
        self.min_margins = np.full(model.n, np.inf)
        self.kept: list[tuple[FloatArray, ...]] = []
        self.finite = True

    def integrate(self, state: list[float]) -> None:
        """Integrate chunk by chunk until the last step or the first overflow."""
        done, start = 0, 0  # steps integrated; step index of the first row of buf
        buf: list[float] = list(state)  # the initial state is step 0
        chunk = _CHUNK * 8 if self.compiled else _CHUNK
        while True:
            m = min(chunk, self.steps - done)
            if self.compiled:
                S = self._compiled(state, m, buf)
                state = S[-1].tolist()
            else:
                try:
                    state = integrate(self.model.rhs, state, self.dt, m, buf)
                except (ValueError, OverflowError):  # e.g. sin(inf): the state overflowed
                    self.finite = False
                S = np.array(buf).reshape(-1, STATE_SIZE)
            done += m
            ok = (np.abs(S) < _OVERFLOW).all(axis=1)  # also False for nan
            if not ok.all():
                S = S[: int(np.argmin(ok))]
                self.finite = False
            if len(S) == 0:
                return
            self.check(start, S)
            if done >= self.steps or not self.finite:
                return
            start += len(S)
            buf = []

    def _compiled(self, state: list[float], m: int, buf: list[float]) -> FloatArray:
        """The states of m compiled steps, after the rows of ``buf`` (the initial state, or none)."""
        mo, inp = self.model, self.model.inputs
        S = integrate_compiled(
            np.array(state),
            self.dt,
            m,
            mo.B,
            mo.rho,
            mo.K,
            mo.D,
            mo.wrench,
            inp.mass,
            mo.J,
            mo.planar,
        )
        return np.concatenate([np.array(buf).reshape(-1, STATE_SIZE), S]) if buf else S

    def check(self, start: int, S: FloatArray) -> None:
        """Cone-check the states S of steps start, start + 1, … and keep the recorded ones."""
        model, dt = self.model, self.dt
        idx = np.arange(start, start + len(S))
        F, margins, disp = model.contacts(
            S[:, 0:3], quaternion_to_matrix(S[:, 3:7]), S[:, 7:10], S[:, 10:13]
        )
        self.min_margins = np.minimum(self.min_margins, margins.min(axis=0))
        bad = margins < self.threshold
        for i in np.flatnonzero(bad.any(axis=0)):
            if int(i) not in self.slipped:
                r = int(np.argmax(bad[:, i]))
                self.slipped[int(i)] = SlipEvent(
                    int(i), float(idx[r] * dt), int(idx[r]), float(margins[r, i])
                )
        keep = (idx % self.record_every == 0) | (idx == self.steps)
        if not self.finite:
            keep[-1] = True  # the last finite state
        self.kept.append(
            (idx[keep] * dt, S[keep], F[keep], margins[keep], model.energy(S[keep], disp[keep]))
        )

    def trajectory(self) -> Trajectory:
        """The recorded response."""
        model = self.model
        t, S, F, margins, energy = (np.concatenate(k) for k in zip(*self.kept, strict=True))
        Rb = quaternion_to_matrix(S[:, 3:7])
        omega = np.einsum("tab,tb->ta", Rb, S[:, 10:13])
        return Trajectory(
            time=t,
            positions=S[:, 0:3].copy(),
            rotations=Rb @ model.Q.T,
            twists=np.concatenate([S[:, 7:10], omega], axis=1),
            contact_forces=F,
            cone_margins=margins,
            energy=energy,
            slips=tuple(sorted(self.slipped.values(), key=lambda e: (e.step, e.contact))),
            min_margins=self.min_margins,
            points=np.array(model.inputs.grasp.points),
            dt=self.dt,
            steps=self.steps,
            record_every=self.record_every,
            finite=self.finite,
        )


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
    planar: Any = None,
    slip_tol: float = 1e-9,
    backend: str = "auto",
) -> Trajectory:
    r"""Simulate the grasped object after an initial disturbance (module doc).

    Parameters
    ----------
    plan_or_grasp
        A ``GraspPlan`` (forces and gains), a :class:`~handctrl.ForcePlan`, a
        :class:`~handctrl.Grasp` or :class:`~handctrl.sim.SimInputs` (see
        :func:`~handctrl.sim.resolve_inputs`).
    disturbance
        The initial :class:`~handctrl.sim.Disturbance` (default: none).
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
    planar
        Planar motion (x, y translation, rotation about z); default the plan's.
    slip_tol
        A contact slips when its margin < −slip_tol·max|f_i|.
    backend
        ``"python"`` (the pure-Python integrator), ``"compiled"`` (the same scheme in a Numba
        kernel, :mod:`handctrl.sim.compiled`; needs the extra ``fast``) or ``"auto"``: compiled
        when Numba is installed and the run has :data:`~handctrl.sim.compiled.AUTO_STEPS` steps
        or more (or the kernel is already loaded), else Python.

    Returns
    -------
    Trajectory
        The recorded response, with the first slip of each contact.
    """
    inp = resolve_inputs(
        plan_or_grasp, forces=forces, kp=kp, kv=kv, mass=mass, inertia=inertia, planar=planar
    )
    return ObjectModel(inp, gravity).simulate(
        Disturbance() if disturbance is None else disturbance,
        duration,
        dt,
        record_every=record_every,
        slip_tol=slip_tol,
        backend=backend,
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
    r"""Contact forces and their rotated-cone margins at given object poses (vectorised).

    Parameters
    ----------
    plan_or_grasp, forces, kp, kv
        As for :func:`simulate`.
    positions, rotations
        Object poses: p (T, 3) [m], R (T, 3, 3) (object → world).
    velocities, angular_velocities
        Optional (T, 3) [m/s] and world angular velocities (T, 3) [rad/s]; default zero.

    Returns
    -------
    forces, margins
        :math:`f_i - K_i\Delta x_i - D_i\dot x_i` (T, n, 3) [N] (eq. 61) and the signed distances
        to the rotated cones (T, n) [N] (eq. 75).
    """
    inp = resolve_inputs(plan_or_grasp, forces=forces, kp=kp, kv=kv, mass=1.0, inertia=np.eye(3))
    model = ObjectModel(inp, False)
    p = as_float_array("positions", positions).reshape(-1, 3)
    R = as_float_array("rotations", rotations).reshape(-1, 3, 3)
    if len(p) != len(R):
        raise GraspError("rotations", f"one rotation per position: ({len(p)}, 3, 3)", f"{len(R)}")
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
