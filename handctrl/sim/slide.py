r"""The free object's slide after a step of the fingers' targets: a reduced-order hybrid model
with stick–slip Coulomb contacts, integrated by time stepping.

The dynamic bound (:mod:`handctrl.gains.dynamic`) asks whether the force step of a target step
leaves a friction cone at t = 0⁺; it does not say how far a contact slides once it does. This
module predicts that length, the **integrated tangential slide over a window after the step**,
from the same quantities: the free object (mass m, inertia :math:`J_o` about O), each fingertip i
as its apparent inertia :math:`\Lambda_i = (J_iM(q)^{-1}J_i^T)^{-1}` (3×3) driven by the
controller's fingertip law toward its stepped target, and rigid Coulomb contacts.

Model (object frame, perturbations from the planned equilibrium; the planned forces
:math:`f_{0,i}` balance the object's external wrench and the fingers' feed-forward, so they drop
out of the motion and stay in the cones):

- object pose :math:`z = (\Delta x, \theta)` (6), :math:`M_o = \operatorname{diag}(mI, J_o)`,

  .. math:: M_o\ddot z = \sum_i G_i^T\Delta f_i - K_g z,\qquad G_i = [I, -\Omega(\rho_i)],\qquad
     K_g = \operatorname{diag}(0, \operatorname{sym}K),

  with K the stiffness tensor of the planned forces (eq. 3, :func:`~handctrl.theory.stiffness_tensor`,
  the term of eq. 62);
- fingertip i at :math:`x_i` (3), its target stepped by :math:`d_i` at t = 0 (the law of
  :class:`~handctrl.control.CartesianLaw`, :math:`f_{d,i} + k_p(x_{d,i} - x_i) - k_v\dot x_i`, the
  reaction :math:`-\Delta f_i` of the object on the finger):

  .. math:: \Lambda_i\ddot x_i = k_p(d_i - x_i) - k_v\dot x_i - \Delta f_i;

  the fingertip is the law's control point, taken as the contact point (for a law holding
  the pad centre, :math:`\Lambda_i` at the pad centre: the contact point moves with it);
- contact i with the relative position :math:`r_i = x_i - G_iz` of the fingertip on the object
  (its tangential part is the slide, its normal part :math:`r_i\cdot n_i` stays 0 while in
  contact) and the total force :math:`f_i = f_{0,i} + \Delta f_i`,
  :math:`f_n = f_i\cdot n_i`, :math:`f_t = f_i - f_nn_i`:

  * **stick**: :math:`\dot r_i = 0` while :math:`|f_t| \le \mu_if_n`;
  * **slide**: :math:`\dot r_i\cdot n_i = 0`, :math:`f_t = \mu_if_n\,\hat v_i` with
    :math:`\hat v_i` the direction of the slide velocity :math:`\dot r_i` (the finger drags the
    object along its slide; the object's friction on the finger opposes it), entered when the
    stick force would leave the cone and left when the slide velocity turns back;
  * **separated**: :math:`f_i = 0` when the stick or slide force would pull (:math:`f_n < 0`),
    until the gap :math:`-r_i\cdot n_i` closes.

Scheme (Moreau's velocity-level time stepping; symplectic Euler for the smooth forces): with
step h, the velocities without the contacts' force perturbations,
:math:`\dot z^* = \dot z - hM_o^{-1}K_gz` and
:math:`\dot x_i^* = \bar\Lambda_i^{-1}(\Lambda_i\dot x_i + hk_p(d_i - x_i))` with the damping
implicit, :math:`\bar\Lambda_i = \Lambda_i + hk_vI`, give the relative velocities
:math:`v^* = \dot x^* - G\dot z^*`; the contacts' impulses :math:`p_i = h\,\Delta f_i` change
them to

.. math:: v^+ = v^* - Wp,\qquad W = \operatorname{blockdiag}(\bar\Lambda_i^{-1}) + GM_o^{-1}G^T

(3n × 3n, constant: the model is linear between mode changes). Each contact's mode gives three
linear rows — stick :math:`v_i^+ = (-r_i\cdot n_i/h)\,n_i`; slide its normal row and
:math:`p_t - \mu_i\hat v_i\,p_n = h(\mu_if_{0,n}\hat v_i - f_{0,t})`; separated :math:`p_i = -hf_{0,i}`
— and the modes are switched (stick → slide when :math:`|f_t| > \mu f_n`, along :math:`f_t`;
slide → stick when :math:`v_t^+\cdot\hat v < 0`; either → separated when :math:`f_n < 0`;
separated → stick when the gap would close), one contact per round (the largest violation, in
that order: switching all at once can cycle), and the rows solved again until they agree (at
most 24 rounds; a step where they still do not is counted, :attr:`FreeSlide.unresolved`). A
sliding contact keeps the direction :math:`\hat v` of its slide velocity at the end of the
previous step (the direction is explicit: an O(h) lag). Then :math:`\dot z^+ = \dot z^* + M_o^{-1}G^Tp`,
:math:`\dot x^+ = \dot x^* - \bar\Lambda^{-1}p`, :math:`z \mathrel{+}= h\dot z^+`,
:math:`x \mathrel{+}= h\dot x^+`.

At t = 0⁺ (the first step: nothing has moved, every contact sticks) this is the dynamic bound's
problem times h, so the first step's force perturbation is exactly
:math:`\Delta f_i(0^+) = E_id_i` of :func:`~handctrl.gains.dynamic.force_step_maps` without
damping (with it, to :math:`O(hk_v/\Lambda)`); while every
contact sticks the model is the glued transient of the dynamic bound (the fingertips move with
the contact points), and the slide is zero. One finger on a pinned object (m → ∞,
:math:`\Lambda = \lambda I`, no damping) stepped by d along the surface from rest slides
:math:`2(d - a)` for :math:`a < d \le 3a`, :math:`a = \mu f_{0,n}/k_p`: it stops at
:math:`t = \pi\sqrt{\lambda/k_p}` and sticks for good (the tests check it).

What it leaves out: the fingers' joint-space dynamics beyond :math:`\Lambda_i` (the posture
term, the null-space motion of a redundant finger: a law holding the pad centre leaves the pad
free to roll, which moves the contact point relative to the spring's point — a model of the
finger at both points, :math:`\ddot x = J_iM^{-1}J_i^T(\ldots)` with
:math:`J_i = [J_{pad}; J_{contact}]`, needs the posture term too, else the contact can slide
along the unrestrained roll without a restoring force), the pads' rolling and spin (a point
contact; with torsional friction the spin shares the cone, which this model does not have), the
contact's compliance (rigid here: where a contact's normal force would vanish it separates and
closes again by rigid impacts, which the scheme resolves roughly), the change of the lever arms
as the contact slides, and gravity's change with the object's rotation (second order).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from handctrl._validation import FloatArray, as_float_array, as_int, as_scalar, read_only
from handctrl.errors import GraspError
from handctrl.gains.damping import suggest_damping
from handctrl.planning.grasp import Grasp
from handctrl.theory.spatial import skew
from handctrl.theory.stability import stiffness_tensor

__all__ = ["FreeSlide", "free_slide", "slide_bound"]

_MAX_ROUNDS = 24  # mode switches per step


@dataclass(frozen=True)
class FreeSlide:
    r"""The predicted response of the free object to a target step (:func:`free_slide`).

    Attributes
    ----------
    kp, kv
        The gains used [N/m], [N·s/m].
    slide
        (n, 3) [m], object frame: each contact's tangential slide over the window, the fingertip's
        net displacement on the object's surface (the integral of the slide velocity).
    length
        (n,) [m]: ``|slide|`` per contact.
    first_slide
        (n,) [s]: the first time each contact slides (nan where it sticks throughout).
    max_cone_use
        (n,): the largest :math:`|f_t|/(\mu f_n)` of the model's forces over the window
        (1 where it slides; inf where the contact separates).
    separated
        (n,) bool: the contact lost its normal force at some time.
    initial_force_step
        (n, 3) [N]: the force perturbation :math:`\Delta f_i` of the first step (t = 0⁺).
    unresolved
        The number of steps whose modes did not agree with their forces and velocities after
        the last round (0 in a trustworthy run; it happens where contacts separate and close
        again, whose rigid impacts the scheme resolves poorly).
    duration, dt
        The window and the step [s].
    """

    kp: float
    kv: float
    slide: FloatArray
    length: FloatArray
    first_slide: FloatArray
    max_cone_use: FloatArray
    separated: np.ndarray
    initial_force_step: FloatArray
    unresolved: int
    duration: float
    dt: float

    @property
    def max_slide(self) -> float:
        """The largest slide over the contacts [m]."""
        return float(self.length.max())


@dataclass(frozen=True)
class _Setup:
    """The model's constant matrices (module doc)."""

    G: FloatArray  # (n, 3, 6)
    Mo_inv: FloatArray  # (6, 6)
    Kg: FloatArray  # (6, 6)
    frames: FloatArray  # (n, 3, 3): rows n, t1, t2
    W_loc: FloatArray  # (3n, 3n) in the contacts' frames
    W_loc_inv: FloatArray
    f0_loc: FloatArray  # (n, 3)
    mu: FloatArray  # (n,)
    steps: FloatArray  # (n, 3)


def _frames(normals: FloatArray) -> FloatArray:
    """Orthonormal frames (n, 3, 3) with rows (n_i, t1_i, t2_i)."""
    out = np.empty((normals.shape[0], 3, 3))
    for i, n in enumerate(normals):
        a = np.eye(3)[int(np.argmin(np.abs(n)))]
        t1 = np.cross(n, a)
        t1 /= np.linalg.norm(t1)
        out[i] = (n, t1, np.cross(n, t1))
    return out


def _inputs(
    grasp: Grasp,
    forces: object,
    tip_inertia: object,
    step: object,
    mass: float | None,
    inertia: object,
) -> tuple[Grasp, FloatArray, FloatArray, FloatArray]:
    """Validated (grasp with mass and inertia, forces (n, 3), the finger's inverse inertia Φ at
    (control point, contact point) (n, 6, 6), steps (n, 3)).
    """
    if not isinstance(grasp, Grasp):
        raise GraspError("grasp", "a Grasp", type(grasp).__name__)
    n = grasp.n
    f = as_float_array("forces", forces, ndim=2)
    if f.shape != (n, 3):
        raise GraspError("forces", f"shape ({n}, 3)", str(f.shape))
    lam = as_float_array("tip_inertia", tip_inertia, ndim=3)
    if lam.shape != (n, 3, 3):
        raise GraspError("tip_inertia", f"shape ({n}, 3, 3)", str(lam.shape))
    lam = 0.5 * (lam + np.swapaxes(lam, 1, 2))
    if np.any(np.linalg.eigvalsh(lam)[:, 0] <= 0.0):
        raise GraspError("tip_inertia", "positive definite 3×3 blocks [kg]", "a singular block")
    li = np.linalg.inv(lam)
    phi = np.block([[li, li], [li, li]])  # Φ at (control point, contact point): one point
    d = as_float_array("step", step)
    if d.shape == (3,):
        d = np.broadcast_to(d, (n, 3))
    elif d.shape != (n, 3):
        raise GraspError("step", f"shape (3,) or ({n}, 3)", str(d.shape))
    m = grasp.mass if mass is None else as_scalar("mass", mass, minimum=0.0, strict=True)
    J = grasp.inertia if inertia is None else as_float_array("inertia", inertia, ndim=2)
    if m is None or J is None:
        raise GraspError("mass", "the object's mass and inertia (here or on the grasp)", "none")
    if J.shape != (3, 3) or np.any(np.linalg.eigvalsh(0.5 * (J + J.T)) <= 0.0):
        raise GraspError("inertia", "a positive definite (3, 3) matrix [kg·m²]", str(J.shape))
    g = grasp
    if grasp.mass is None or grasp.inertia is None or mass is not None or inertia is not None:
        g = dataclasses.replace(grasp, mass=float(m), inertia=np.array(J, dtype=float))
    return g, np.array(f, dtype=float), np.array(phi, dtype=float), np.array(d, dtype=float)


def _setup(grasp: Grasp, f0: FloatArray, contact: FloatArray, steps: FloatArray) -> _Setup:
    """The constant matrices of the module doc."""
    assert grasp.mass is not None and grasp.inertia is not None
    n = grasp.n
    G = np.concatenate([np.broadcast_to(np.eye(3), (n, 3, 3)), -skew(grasp.points)], axis=2)
    Mo = np.zeros((6, 6))
    Mo[:3, :3] = grasp.mass * np.eye(3)
    Mo[3:, 3:] = grasp.inertia
    Mo_inv = np.asarray(np.linalg.inv(Mo), dtype=np.float64)
    K = stiffness_tensor(grasp.points, f0)
    Kg = np.zeros((6, 6))
    Kg[3:, 3:] = 0.5 * (K + K.T)
    Gall = G.reshape(3 * n, 6)
    W = Gall @ Mo_inv @ Gall.T
    for i in range(n):
        W[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] += contact[i]
    frames = _frames(np.asarray(grasp.normals))
    R = np.zeros((3 * n, 3 * n))
    for i in range(n):
        R[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = frames[i]
    W_loc = R @ W @ R.T
    return _Setup(
        G=G,
        Mo_inv=Mo_inv,
        Kg=Kg,
        frames=frames,
        W_loc=W_loc,
        W_loc_inv=np.linalg.inv(W_loc),
        f0_loc=np.einsum("iab,ib->ia", frames, f0),
        mu=np.asarray(grasp.mu, dtype=float),
        steps=steps,
    )


STICK, SLIDE, FREE = 0, 1, 2


def _contact_impulses(
    s: _Setup,
    v: FloatArray,
    r_n: FloatArray,
    modes: np.ndarray,
    tdir: FloatArray,
    h: float,
) -> tuple[FloatArray, bool]:
    """The impulses p (n, 3), contact frames, for the velocities v (n, 3) (contact frames) and the
    given modes (updated in place with the slide directions ``tdir`` (n, 2)) (module doc).
    """
    n = v.shape[0]
    target = np.zeros((n, 3))
    target[:, 0] = -r_n / h
    f0h = s.f0_loc * h
    mu, rn = s.mu.tolist(), r_n.tolist()
    for _ in range(_MAX_ROUNDS):
        if not modes.any():
            p: FloatArray = (s.W_loc_inv @ (v - target).ravel()).reshape(n, 3)
        else:
            A = s.W_loc.copy()
            b = (v - target).ravel()
            for j in np.flatnonzero(modes):
                i = int(j)
                rows = slice(3 * i, 3 * i + 3)
                if modes[i] == FREE:
                    A[rows] = 0.0
                    A[rows, rows] = np.eye(3)
                    b[rows] = -f0h[i]
                else:
                    t = tdir[i]
                    A[3 * i + 1 : 3 * i + 3] = 0.0
                    A[3 * i + 1 : 3 * i + 3, 3 * i + 1 : 3 * i + 3] = np.eye(2)
                    A[3 * i + 1 : 3 * i + 3, 3 * i] = -s.mu[i] * t
                    b[3 * i + 1 : 3 * i + 3] = s.mu[i] * f0h[i, 0] * t - f0h[i, 1:]
            p = np.asarray(np.linalg.solve(A, b), dtype=np.float64).reshape(n, 3)
        total = f0h + p
        v_new = v - (s.W_loc @ p.ravel()).reshape(n, 3)
        # the violations, one switched per round (a pulling contact first, then a force off its
        # cone, a slide turning back, a gap closing; the largest of its kind): switching all at
        # once can cycle
        worst = [0.0, 0.0, 0.0, 0.0]  # pull, off the cone, slide turning back, gap closing
        which = [-1, -1, -1, -1]
        tot, vn, ms = total.tolist(), v_new.tolist(), modes.tolist()
        for i in range(n):
            m = ms[i]
            cand: tuple[tuple[int, float], ...]
            if m == FREE:
                cand = ((3, rn[i] + h * vn[i][0]),)
            elif m == STICK:
                off = math.hypot(tot[i][1], tot[i][2]) - mu[i] * tot[i][0] * (1.0 + 1e-12)
                cand = ((0, -tot[i][0]), (1, off))
            else:
                back = -(vn[i][1] * tdir[i, 0] + vn[i][2] * tdir[i, 1])
                cand = ((0, -tot[i][0]), (2, back))
            for kind, value in cand:
                if value > worst[kind]:
                    worst[kind], which[kind] = value, i
        if which[0] >= 0:
            modes[which[0]] = FREE
        elif which[1] >= 0:
            i = which[1]
            modes[i], tdir[i] = SLIDE, total[i, 1:] / math.hypot(tot[i][1], tot[i][2])
        elif which[2] >= 0:
            modes[which[2]] = STICK
        elif which[3] >= 0:
            modes[which[3]] = STICK
        else:
            return p, True
    return p, False


def free_slide(
    grasp: Grasp,
    forces: object,
    tip_inertia: object,
    kp: float,
    step: object,
    *,
    kv: float | None = None,
    mass: float | None = None,
    inertia: object = None,
    duration: float = 0.5,
    dt: float = 1e-4,
) -> FreeSlide:
    r"""The free object's response to a step of the fingers' targets (module doc): the slide of
    every contact over ``duration`` after the step.

    Parameters
    ----------
    grasp
        The grasp (points, inward normals, μ; its mass and inertia unless given here).
    forces
        The planned forces the fingers apply on the object (n, 3) [N], in equilibrium.
    tip_inertia
        The fingertips' apparent inertias :math:`\Lambda_i` (n, 3, 3) [kg], object frame
        (e.g. :func:`~handctrl.hand.apparent_inertia` rotated into the object's axes).
    kp
        The fingertip gain [N/m] (stiffness :math:`k_pI` at every fingertip).
    step
        The step of the targets, (3,) common to all fingers or (n, 3) [m], object frame.
    kv
        The fingertip damping [N·s/m]; default the gain selector's
        (:func:`~handctrl.gains.suggest_damping` with unit weights: the least-damped mode of
        eq. 62 critically damped).
    mass, inertia
        The object's mass [kg] and inertia about O (3, 3) [kg·m²], when the grasp has none.
    duration, dt
        The window after the step and the time step [s].

    Returns
    -------
    FreeSlide
        The slides, the first slide times, the cone use and the t = 0⁺ force step.

    Raises
    ------
    GraspError
        On bad input, naming the argument.
    """
    g, f0, phi, steps = _inputs(grasp, forces, tip_inertia, step, mass, inertia)
    k = as_scalar("kp", kp, minimum=0.0)
    T = as_scalar("duration", duration, minimum=0.0, strict=True)
    h = as_scalar("dt", dt, minimum=0.0, strict=True)
    nsteps = as_int("duration / dt", max(1, round(T / h)), maximum=10_000_000)
    fn0 = np.einsum("ia,ia->i", f0, np.asarray(g.normals))
    if np.any(fn0 <= 0.0) or np.any(
        np.linalg.norm(f0 - fn0[:, None] * np.asarray(g.normals), axis=1)
        > np.asarray(g.mu) * fn0 * (1.0 + 1e-9)
    ):
        raise GraspError("forces", "forces inside their friction cones", "a force outside")
    if kv is None:
        K = stiffness_tensor(g.points, f0)
        c, _ = suggest_damping(g, g.points, 0.5 * (K + K.T), np.ones(g.n), max(k, 1e-9))
        c = float(c) if math.isfinite(c) else 0.0
    else:
        c = as_scalar("kv", kv, minimum=0.0)
    n = g.n
    # the finger at (control point, contact point), here one point: Φ = [[Λ⁻¹, Λ⁻¹], [Λ⁻¹, Λ⁻¹]];
    # the damping implicit: u⁺ = B (u + h Φ_{·p} k_p(d − x_p) − Φ_{·c} p), B = (I + h k_v Φ S)⁻¹
    B = np.linalg.inv(np.eye(6) + h * c * np.concatenate([phi[:, :, :3], np.zeros((n, 6, 3))], 2))
    Bp = B @ phi[:, :, :3]  # (n, 6, 3): the response to the spring force at the control point
    Bc = B @ phi[:, :, 3:]  # (n, 6, 3): to the contact force at the contact point
    s = _setup(g, f0, Bc[:, 3:], steps)
    hk = h * k
    z, zd = np.zeros(6), np.zeros(6)
    xp, xc = np.zeros((n, 3)), np.zeros((n, 3))  # control and contact points
    u = np.zeros((n, 6))  # their velocities
    modes = np.zeros(n, dtype=np.int64)
    tdir = np.zeros((n, 2))
    first = np.full(n, np.nan)
    use = np.zeros(n)
    separated = np.zeros(n, dtype=bool)
    initial = np.zeros((n, 3))
    slide = np.zeros((n, 3))  # contact frames
    unresolved = 0
    G, F = s.G, s.frames
    for step_k in range(nsteps):
        zs = zd - h * (s.Mo_inv @ (s.Kg @ z))
        us = np.einsum("iab,ib->ia", B, u) + np.einsum("iab,ib->ia", Bp, hk * (steps - xp))
        v = np.einsum("iab,ib->ia", F, us[:, 3:] - G @ zs)
        r_n = np.einsum("ia,ia->i", F[:, 0], xc - G @ z)
        for i in np.flatnonzero(modes == SLIDE):  # the slide's direction: its last velocity
            vt = F[i, 1:] @ (u[i, 3:] - G[i] @ zd)
            a = math.hypot(vt[0], vt[1])
            if a > 0.0:
                tdir[i] = vt / a
        p, resolved = _contact_impulses(s, v, r_n, modes, tdir, h)
        unresolved += not resolved
        pw = np.einsum("iba,ib->ia", F, p)  # object frame [N·s]
        if step_k == 0:
            initial = pw / h
        zd = zs + s.Mo_inv @ np.einsum("iaj,ia->j", G, pw)
        u = us - np.einsum("iab,ib->ia", Bc, pw)
        z = z + h * zd
        xp = xp + h * u[:, :3]
        xc = xc + h * u[:, 3:]
        t = step_k * h
        sliding = modes == SLIDE
        if sliding.any():  # the slide: h v_t⁺ of the sliding contacts (a stuck one has v⁺ = 0)
            v_new = np.einsum("iab,ib->ia", F, u[:, 3:] - G @ zd)
            slide[sliding] += h * (v_new[sliding] - v_new[sliding, :1] * np.array([1.0, 0, 0]))
        first = np.where(sliding & np.isnan(first), t, first)
        free = modes == FREE
        separated |= free
        tot = s.f0_loc + p / h
        with np.errstate(divide="ignore", invalid="ignore"):
            cu = np.hypot(tot[:, 1], tot[:, 2]) / (s.mu * tot[:, 0])
        use = np.maximum(use, np.where(free | (tot[:, 0] <= 0.0), np.inf, cu))
    slide = np.einsum("iba,ib->ia", F, slide)  # object frame
    separated.setflags(write=False)
    return FreeSlide(
        kp=k,
        kv=c,
        slide=read_only(slide),
        length=read_only(np.linalg.norm(slide, axis=1)),
        first_slide=read_only(first),
        max_cone_use=read_only(use),
        separated=separated,
        initial_force_step=read_only(initial),
        unresolved=unresolved,
        duration=T,
        dt=h,
    )


def slide_bound(
    grasp: Grasp,
    forces: object,
    tip_inertia: object,
    step: object,
    threshold: float,
    *,
    k_start: float,
    k_max: float | None = None,
    kv: Callable[[float], float] | None = None,
    mass: float | None = None,
    inertia: object = None,
    duration: float = 0.5,
    dt: float = 1e-4,
    rtol: float = 1e-3,
) -> float:
    r"""The dynamic upper bound defined by a slide threshold: the least gain k_p [N/m] at which
    the predicted slide of :func:`free_slide` (the largest over the contacts, over ``duration``
    after the target ``step``) exceeds ``threshold`` [m].

    The gain is scanned upward from ``k_start`` by factors of 1.1 until the slide exceeds the
    threshold, then bisected (in log k) to ``rtol`` between the last gain below and the first
    above (the slide need not grow monotonically with k_p where contacts separate: the scan
    finds the first crossing on its grid). inf when it stays below up to ``k_max`` (default
    1000 × ``k_start``); ``k_start`` itself when the slide already exceeds the threshold there.

    Parameters
    ----------
    grasp, forces, tip_inertia, step, mass, inertia, duration, dt
        As for :func:`free_slide`.
    threshold
        The slide [m] that counts as a slip (e.g. 5e-5, the MuJoCo experiments' 0.05 mm).
    k_start
        The gain to start from [N/m], > 0 (e.g. the static upper bound).
    k_max
        The largest gain tried [N/m].
    kv
        The damping as a function of k_p; default the gain selector's at each k_p.
    rtol
        Relative width of the final bracket.

    Returns
    -------
    float
        The crossing gain [N/m] (the geometric midpoint of the final bracket), or inf.

    Raises
    ------
    GraspError
        On bad input, naming the argument.
    """
    thr = as_scalar("threshold", threshold, minimum=0.0, strict=True)
    k0 = as_scalar("k_start", k_start, minimum=0.0, strict=True)
    kmax = 1000.0 * k0 if k_max is None else as_scalar("k_max", k_max, minimum=k0)
    tol = as_scalar("rtol", rtol, minimum=0.0, strict=True)

    def slid(k: float) -> bool:
        res = free_slide(
            grasp,
            forces,
            tip_inertia,
            k,
            step,
            kv=None if kv is None else kv(k),
            mass=mass,
            inertia=inertia,
            duration=duration,
            dt=dt,
        )
        return res.max_slide > thr

    if slid(k0):
        return k0
    lo, hi = k0, k0
    while True:
        hi = min(1.1 * lo, kmax)
        if slid(hi):
            break
        if hi >= kmax:
            return math.inf
        lo = hi
    while hi / lo > 1.0 + tol:
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if slid(mid) else (mid, hi)
    return math.sqrt(lo * hi)
