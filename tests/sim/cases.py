"""Grasps shared by the tests of handctrl.sim: the paper's sphere, a spatial sphere, random ones.

Independent references used there: energy balance, convergence order, the matrix exponential of
the linear model, closed forms of the paper (eqs. 74, 79, 80 and the §7 rotation bound),
brute-force contact forces, scipy's rotations.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.spatial.transform import Rotation

import handctrl as hc
from handctrl.gains import suggest_damping
from handctrl.shapes import Box, Sphere, SuperEllipse
from handctrl.sim import Trajectory, linear_model

A, MU, FN = 0.1, 0.2, 5.0  # the paper's sphere (§6–7): radius [m], friction, normal force [N]
SEEDS = range(24)


def paper_sphere(psi: float = np.pi / 4, ft: float = 0.0) -> tuple[hc.Grasp, np.ndarray]:
    """The four-finger sphere of §5–7 (SuperEllipse m = 2, a = b), as a 3-D rigid body of 1 kg."""
    c = SuperEllipse(A, A, 2).contacts(psi, fn=FN, ft=ft)
    ball = Sphere.with_mass(A, 1.0)
    assert c.forces is not None
    return hc.Grasp(c.points, c.normals, MU, mass=ball.mass, inertia=ball.inertia), c.forces


def tetra_sphere() -> tuple[hc.Grasp, np.ndarray]:
    """A spatial 4-contact grasp of a 5 cm, 0.3 kg ball under gravity (tetrahedral contacts)."""
    d = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / np.sqrt(3.0)
    d = d @ Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix().T
    ball = Sphere.with_mass(0.05, 0.3)
    g = hc.Grasp.with_gravity(0.05 * d, -d, 0.5, ball.mass, inertia=ball.inertia, f_max=20.0)
    plan = hc.plan_forces(g, reference=3.0)
    assert plan.status == "unstable"  # every admissible distribution on a sphere is (L < 0)
    return g, plan.forces


@functools.cache
def random_unstable(seed: int) -> tuple[hc.Grasp, np.ndarray]:
    """A random 4-contact sphere (even seeds) or box (odd seeds) grasp under gravity whose
    planner status is "unstable". Forces are planned with 80 % of μ (a friction reserve), so
    that the true cones leave a margin (at least 0.02 N at every contact) and the
    contact-stability limits are not zero."""
    rng = np.random.default_rng(7000 + seed)
    while True:
        d = rng.normal(size=(4, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        mu = rng.uniform(0.4, 0.9)
        if seed % 2 == 0:
            shape: Sphere | Box = Sphere.with_mass(0.05, 0.3)
            p, nrm = 0.05 * d, -d
        else:
            shape = Box.with_mass((0.08, 0.06, 0.04), 0.3)
            half = shape.half
            axis = np.argmax(np.abs(d) / half, axis=1)
            p = d / np.max(np.abs(d) / half, axis=1, keepdims=True)
            nrm = np.zeros((4, 3))
            nrm[np.arange(4), axis] = -np.sign(p[np.arange(4), axis])
        g = hc.Grasp.with_gravity(p, nrm, mu, shape.mass, inertia=shape.inertia, f_max=20.0)
        plan = hc.plan_forces(g.replace(mu=0.8 * g.mu), reference=2.0)
        # a contact at the apex of its cone (f_n = f_min) has no room for any rotation: skip it
        if plan.status == "unstable" and hc.cone_margin(plan.forces, g.normals, g.mu).min() > 0.02:
            return g, plan.forces


def selector_damping(g: hc.Grasp, f: np.ndarray, kp: float) -> float:
    """The gain selector's damping (least-damped mode of eq. 62 critical) at gain kp."""
    K = hc.stiffness_tensor(g.points, f)
    kv, _ = suggest_damping(g, g.points, 0.5 * (K + K.T), np.ones(g.n), kp)
    return kv


def fitted_rate(traj: Trajectory) -> float:
    """Slope of log(deviation) over the second half of the run [1/s]."""
    k = len(traj.time) // 2
    return float(np.polyfit(traj.time[k:], np.log(traj.deviation[k:]), 1)[0])


def fibonacci_axes(n: int) -> np.ndarray:
    """n unit vectors spread evenly over the sphere (a Fibonacci lattice)."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    r = np.sqrt(1 - z * z)
    phi = np.pi * (1 + 5**0.5) * k
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def settle_time(g: hc.Grasp, f: np.ndarray, kp: float, kv: float) -> float:
    """Five time constants of the slowest mode of eq. 62, within [1, 5] s."""
    lm = linear_model(g, forces=f, kp=kp, kv=kv)
    return float(np.clip(5.0 * lm.time_constant, 1.0, 5.0))
