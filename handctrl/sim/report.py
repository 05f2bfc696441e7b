r"""Prediction vs. simulation: the worst initial translation and the report of ``handctrl simulate``.

:func:`worst_translation` is the translation of least size that brings a contact force to the
surface of its Coulomb cone (eq. 75) under the finger springs of eq. 61 (for scalar gains the exact
translational limit of §7). :func:`run_simulation_report` simulates a plan with
:func:`handctrl.sim.simulate`'s model after its design disturbance and compares the outcome with
the verdict of the linearised closed loop of eq. 62 (:func:`handctrl.sim.linear_model`).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from handctrl._validation import FloatArray
from handctrl.sim.inputs import SimInputs, resolve_inputs
from handctrl.sim.linear import LinearModel, linear_model
from handctrl.sim.rigid_body import ObjectModel
from handctrl.sim.trajectory import Disturbance, SlipEvent, Trajectory
from handctrl.theory.friction import cone_distance, normal_parts, normal_tangential
from handctrl.theory.spatial import tangents

__all__ = [
    "FLIP_ANGLE",
    "SimulationReport",
    "WorstTranslation",
    "run_simulation_report",
    "worst_translation",
]

#: A run whose object turns by more than this from its nominal pose has "diverged" [rad].
FLIP_ANGLE = np.pi / 2


class WorstTranslation(NamedTuple):
    """The smallest initial translation that puts a contact on its cone surface (at rest)."""

    direction: FloatArray  #: unit direction (3,)
    size: float  #: [m]
    contact: int  #: the contact that reaches its cone surface first
    per_contact: FloatArray  #: (n,) size per contact along its own worst direction [m]


def worst_translation(
    plan_or_grasp: Any, *, forces: Any = None, kp: Any = None, planar: Any = None
) -> WorstTranslation:
    r"""The translation of least size that brings a contact force to its cone surface at t = 0.

    The nearest point of the cone surface to :math:`f_i` lies along the outward normal of the
    lateral surface :math:`\nu_i = (\hat t_i - \mu_i n_i)/\sqrt{1+\mu_i^2}` (:math:`\hat t_i` the
    direction of the tangential force), at the distance :math:`m_i = (\mu_i f_n - |f_t|)/
    \sqrt{1+\mu_i^2}`. A translation d·u changes the force by :math:`-K_i d u`, so the worst
    direction is :math:`u = -K_i\nu_i/|K_i\nu_i|` and the size :math:`d_i = m_i/|K_i\nu_i|`
    (scalar gains: :math:`m_i/k_{pi}`, the exact translational limit of §7).

    Planar problems (``planar``, default the plan's) take the in-plane tangent where a contact
    has no tangential force, and the direction's in-plane part (exact for in-plane forces and
    normals with scalar gains, for which ν_i lies in the plane).
    """
    inp = resolve_inputs(
        plan_or_grasp,
        forces=forces,
        kp=kp,
        kv=0.0,
        mass=1.0,
        inertia=np.eye(3),
        planar=planar,
    )
    g, f = inp.grasp, inp.forces
    nrm, mu = g.normals, g.mu
    _, ft = normal_tangential(f, nrm)
    size_t = np.linalg.norm(ft, axis=1)
    t1, _ = tangents(nrm)
    if inp.planar:  # the tangent in the plane: z × n (normals in the plane)
        flat = np.cross([0.0, 0.0, 1.0], nrm)
        size = np.linalg.norm(flat, axis=1, keepdims=True)
        t1 = np.where(size > 1e-12, flat / np.maximum(size, 1e-300), t1)
    that = np.where(
        size_t[:, None] > 1e-12 * np.abs(f).max(), ft / np.maximum(size_t, 1e-300)[:, None], t1
    )
    root = np.sqrt(1.0 + mu * mu)
    nu = (that - mu[:, None] * nrm) / root[:, None]
    margin = cone_distance(*normal_parts(f, nrm), mu)
    Knu = np.einsum("iab,ib->ia", inp.kp, nu) if inp.matrix_gains else inp.kp[:, None] * nu
    strength = np.linalg.norm(Knu, axis=1)
    with np.errstate(divide="ignore"):
        sizes = np.where(strength > 0, np.maximum(margin, 0.0) / strength, np.inf)
    i = int(np.argmin(sizes))
    u = -Knu[i] / strength[i] if strength[i] > 0 else -nu[i]
    if inp.planar:
        u = np.array([u[0], u[1], 0.0])
        size_u = float(np.linalg.norm(u))
        u = u / size_u if size_u > 1e-12 else np.array([1.0, 0.0, 0.0])
    return WorstTranslation(u, float(sizes[i]), i, sizes)


@dataclass(frozen=True, eq=False)
class SimulationReport:
    """Prediction (eq. 62) vs. simulation for one disturbance: what ``handctrl simulate`` prints.

    ``outcome`` is ``"diverged"`` (overflow; or the deviation over the last 10 % of the run
    > 2 × over the first 10 %; or the object left the neighbourhood of its pose that the linear
    model speaks of: it turned by more than :data:`FLIP_ANGLE` or a contact moved by more than
    the grasp's reach max |ρ_i| — a flip is never "bounded", whatever the contact displacement
    does), ``"converged"`` (< 0.5 ×), ``"at rest"`` (no deviation at all) or ``"bounded"``.
    ``lost`` says why a run left the neighbourhood (``"turned"``, ``"moved"``, or ``""``).
    """

    outcome: str
    growth: float
    initial_deviation: float  #: [m]
    max_deviation: float  #: [m]
    final_deviation: float  #: [m]
    first_slip: SlipEvent | None
    slipped_contacts: tuple[int, ...]
    max_rotation: float  #: [rad] largest rotation from the nominal pose
    lost: str  #: "turned", "moved" or "" (see the class doc)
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
            f"{self.final_deviation:.3g} m (growth {self.growth:.3g}×), rotation max "
            f"{np.degrees(self.max_rotation):.3g}°"
            + {
                "": "",
                "turned": f" (turned by more than {np.degrees(FLIP_ANGLE):.0f}°)",
                "moved": " (a contact moved by more than the grasp's reach)",
            }[self.lost],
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
    wt = worst_translation(inp.grasp, forces=inp.forces, kp=inp.kp, planar=inp.planar)
    axis = lin.unstable_direction[3:]
    axis = axis / np.linalg.norm(axis) if np.linalg.norm(axis) > 1e-6 else np.array([0, 0, 1.0])
    if inp.planar:  # rotation about z only
        axis = np.array([0.0, 0.0, 1.0 if axis[2] >= 0.0 else -1.0])
    return Disturbance(translation=d * wt.direction, rotation=theta * axis)


def _planned_loads(plan: Any, inp: SimInputs) -> Any:
    r"""The wrench besides the finger forces of a plan: the grasp's, plus the constant couples
    :math:`T\tau` of the torsions a soft plan carries (:attr:`~handctrl.ForcePlan.torsions`;
    fixed in space as the forces are); ``True`` (the grasp's) for a plan without torsions.
    """
    fp = getattr(plan, "force_plan", plan)
    tau = getattr(fp, "torsions", None)
    if tau is None or not np.any(tau):
        return True
    g = inp.grasp
    return np.asarray(g.wrench + g.torsion_matrix @ tau, dtype=np.float64)


def _outcome(traj: Trajectory, reach: float) -> tuple[str, float, str]:
    """(outcome, growth, lost) of a run (:class:`SimulationReport`)."""
    dev = traj.deviation
    growth = traj.growth()
    turned = float(traj.rotation_angles.max())
    lost = "turned" if turned > FLIP_ANGLE else "moved" if float(dev.max()) > reach else ""
    if not traj.finite or growth > 2.0 or lost:
        return "diverged", growth, lost
    if float(dev.max()) == 0.0 and turned == 0.0:
        return "at rest", growth, lost
    # converged: the contacts and the object's turn both come back (a rotation about an axis
    # through every contact, e.g. a pinch's spin, moves no contact: it stays "bounded")
    back = growth < 0.5 and _turn_growth(traj) < 0.5
    return ("converged" if back else "bounded"), growth, lost


def _turn_growth(traj: Trajectory, fraction: float = 0.1) -> float:
    """The largest turn from the nominal pose over the last ``fraction`` of the run / over the
    first (0 for a run that does not turn), as :meth:`Trajectory.growth` of the contacts.
    """
    a = traj.rotation_angles
    k = max(1, int(np.ceil(fraction * len(a))))
    first = float(a[:k].max())
    return 0.0 if first <= 1e-12 else float(a[-k:].max()) / first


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
    planar: Any = None,
) -> SimulationReport:
    r"""Simulate a plan and compare with its linear model (for ``handctrl simulate CONFIG``).

    The external wrench (``gravity=True``) is the grasp's, plus the couples of the torsions a
    soft plan carries (constant in the world, as the finger set-points are). The finger springs
    are the paper's translational springs at the contact points (a soft contact's rotational
    stiffness is not simulated).

    Defaults: the disturbance is the plan's design disturbance (``gains.disturbance`` along the
    worst translation direction and ``gains.rotation`` about the weakest stiffness axis; 1 % of
    the grasp's reach and 0.01 rad when the plan has none); the duration is eight time
    constants of the slowest mode of eq. 62, within [1, 60] s. Planar plans (``planar``, default
    the plan's) are simulated and linearised in their plane.
    """
    inp = resolve_inputs(plan_or_grasp, forces=forces, kp=kp, kv=kv, planar=planar)
    if gravity is True and forces is None:
        gravity = _planned_loads(plan_or_grasp, inp)
    lin = linear_model(inp)
    if disturbance is None:
        disturbance = _default_disturbance(plan_or_grasp, inp, lin)
    if duration is None:
        duration = float(np.clip(8.0 * lin.time_constant, 1.0, 60.0))
    model = ObjectModel(inp, gravity)
    t0 = _time.perf_counter()
    traj = model.simulate(disturbance, duration, dt, record_every=record_every)
    wall = _time.perf_counter() - t0
    dev = traj.deviation
    reach = float(np.linalg.norm(inp.grasp.points, axis=1).max())
    outcome, growth, lost = _outcome(traj, reach)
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
        max_rotation=float(traj.rotation_angles.max()),
        lost=lost,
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
