r"""The right-hand sides of Newton–Euler that :mod:`handctrl.sim.integrator` integrates.

The forces on the object are the fingers' constant set-points f_i (world) at the material points
:math:`x_i = p + R\rho_i`, the springs/dampers of eq. 61 anchored at the nominal contact positions
a_i, :math:`-K_i(x_i - a_i) - D_i\dot x_i` with :math:`\dot x_i = v + R(w\times\rho_i)`, and the
external wrench (force at O and moment, both constant in the world).

With scalar gains k_i, c_i every sum over the contacts folds into a few constant aggregates, so one
evaluation costs the same for any number of contacts (ρ_i in body coordinates, f_i, a_i world):

.. math:: F = F_0 + \textstyle\sum k_i a_i - k\,p - c\,v - R(s_k + w\times s_c),\qquad
   \tau_b = \operatorname{ax}(A R) - s_k\times R^Tp - s_c\times R^Tv - J_c w + R^T w_m,

with :math:`s_k = \sum k_i\rho_i`, :math:`s_c = \sum c_i\rho_i`,
:math:`A = \sum_i \rho_i (f_i + k_i a_i)^T`,
:math:`J_c = \sum c_i \Omega(\rho_i)^T\Omega(\rho_i)` and
:math:`\operatorname{ax}(P) = (P_{yz}-P_{zy}, P_{zx}-P_{xz}, P_{xy}-P_{yx})`
(:math:`\sum a\times b = \operatorname{ax}(\sum a b^T)`); :math:`J_c` is the rotational block of
:func:`handctrl.theory.spatial.grasp_stiffness` with the weights c_i. Matrix gains (K_i, D_i 3×3,
world) use a loop over the contacts.

A right-hand side (:class:`Rhs`) takes the position p, the rotation matrix R (row-major, 9
floats), v and w, and returns the world linear and the body angular accelerations (6 floats), in
pure-Python floats: unrolled by hand on purpose, as the integrator is.
"""

from __future__ import annotations

from typing import Protocol

from handctrl._validation import FloatArray
from handctrl.theory.spatial import grasp_stiffness

__all__ = ["Accelerations", "Rhs", "matrix_gain_rhs", "planar_rhs", "scalar_gain_rhs"]

#: World linear acceleration (3) [m/s²] and body angular acceleration (3) [rad/s²].
Accelerations = tuple[float, float, float, float, float, float]


class Rhs(Protocol):
    """The accelerations of the object at a state: p (3), R row-major (9), v (3), body w (3)."""

    def __call__(
        self,
        px: float,
        py: float,
        pz: float,
        r0: float,
        r1: float,
        r2: float,
        r3: float,
        r4: float,
        r5: float,
        r6: float,
        r7: float,
        r8: float,
        vx: float,
        vy: float,
        vz: float,
        wx: float,
        wy: float,
        wz: float,
        /,
    ) -> Accelerations:
        """(a_x, a_y, a_z) world and (ẇ_x, ẇ_y, ẇ_z) body [m/s², rad/s²]."""
        ...


def scalar_gain_rhs(
    forces: FloatArray,
    rho: FloatArray,
    anchors: FloatArray,
    kp: FloatArray,
    kv: FloatArray,
    wrench: FloatArray,
    mass: float,
    moments: FloatArray,
) -> Rhs:
    r"""The right-hand side for scalar gains, from the aggregates of the module doc.

    Parameters
    ----------
    forces
        The finger set-points f_i (n, 3) [N], world.
    rho
        The contact points ρ_i (n, 3) [m], body (principal) frame.
    anchors
        The spring anchors a_i (n, 3) [m], world.
    kp, kv
        k_i (n,) [N/m] and c_i (n,) [N·s/m].
    wrench
        The external wrench (6,) [N, N·m]: force at O and moment, both constant in the world.
    mass, moments
        m [kg] and the principal moments of inertia J (3,) [kg·m²].
    """
    F0 = forces.sum(axis=0) + wrench[:3] + kp @ anchors  # F_0 + Σ k_i a_i, constant (world)
    A = rho.T @ (forces + kp[:, None] * anchors)
    Jc = grasp_stiffness(rho, kv)[3:, 3:]
    g0, g1, g2 = F0.tolist()
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = A.tolist()
    skx, sky, skz = (kp @ rho).tolist()
    scx, scy, scz = (kv @ rho).tolist()
    (c00, c01, c02), (c10, c11, c12), (c20, c21, c22) = Jc.tolist()
    ktot, ctot, inv_m = float(kp.sum()), float(kv.sum()), 1.0 / mass
    j1, j2, j3 = moments.tolist()
    i1, i2, i3 = 1.0 / j1, 1.0 / j2, 1.0 / j3
    d1, d2, d3 = j3 - j2, j1 - j3, j2 - j1
    mx, my, mz = wrench[3:].tolist()
    moment = mx != 0.0 or my != 0.0 or mz != 0.0

    def rhs(px, py, pz, r0, r1, r2, r3, r4, r5, r6, r7, r8, vx, vy, vz, wx, wy, wz):  # an Rhs
        ux = skx + wy * scz - wz * scy
        uy = sky + wz * scx - wx * scz
        uz = skz + wx * scy - wy * scx
        fx = g0 - ktot * px - ctot * vx - (r0 * ux + r1 * uy + r2 * uz)
        fy = g1 - ktot * py - ctot * vy - (r3 * ux + r4 * uy + r5 * uz)
        fz = g2 - ktot * pz - ctot * vz - (r6 * ux + r7 * uy + r8 * uz)
        qx = r0 * px + r3 * py + r6 * pz  # Rᵀ p
        qy = r1 * px + r4 * py + r7 * pz
        qz = r2 * px + r5 * py + r8 * pz
        bx = r0 * vx + r3 * vy + r6 * vz  # Rᵀ v
        by = r1 * vx + r4 * vy + r7 * vz
        bz = r2 * vx + r5 * vy + r8 * vz
        # τ_b = ax(A R) − s_k × Rᵀp − s_c × Rᵀv − J_c w, one line pair per body axis (unrolled)
        # fmt: off
        tx = (a10 * r2 + a11 * r5 + a12 * r8 - a20 * r1 - a21 * r4 - a22 * r7
              - (sky * qz - skz * qy) - (scy * bz - scz * by) - (c00 * wx + c01 * wy + c02 * wz))
        ty = (a20 * r0 + a21 * r3 + a22 * r6 - a00 * r2 - a01 * r5 - a02 * r8
              - (skz * qx - skx * qz) - (scz * bx - scx * bz) - (c10 * wx + c11 * wy + c12 * wz))
        tz = (a00 * r1 + a01 * r4 + a02 * r7 - a10 * r0 - a11 * r3 - a12 * r6
              - (skx * qy - sky * qx) - (scx * by - scy * bx) - (c20 * wx + c21 * wy + c22 * wz))
        # fmt: on
        if moment:
            tx += r0 * mx + r3 * my + r6 * mz
            ty += r1 * mx + r4 * my + r7 * mz
            tz += r2 * mx + r5 * my + r8 * mz
        # Newton, and Euler's equations about the principal axes: J ẇ = τ_b − w × J w
        return (fx * inv_m, fy * inv_m, fz * inv_m,
                (tx - d1 * wy * wz) * i1, (ty - d2 * wz * wx) * i2, (tz - d3 * wx * wy) * i3)  # fmt: skip

    return rhs


def matrix_gain_rhs(
    forces: FloatArray,
    rho: FloatArray,
    anchors: FloatArray,
    kp: FloatArray,
    kv: FloatArray,
    wrench: FloatArray,
    mass: float,
    moments: FloatArray,
) -> Rhs:
    """The right-hand side for per-contact stiffness and damping matrices K_i, D_i (n, 3, 3)
    (world frame), by a loop over the contacts; the other parameters as for
    :func:`scalar_gain_rhs`.
    """
    contacts = [  # f_i + K_i a_i (constant), ρ_i (body), K_i, D_i (row-major)
        (*(fi + Ki @ ai).tolist(), *pi.tolist(), *Ki.ravel().tolist(), *Di.ravel().tolist())
        for fi, pi, ai, Ki, Di in zip(forces, rho, anchors, kp, kv, strict=True)
    ]
    e0, e1, e2 = wrench[:3].tolist()
    j1, j2, j3 = moments.tolist()
    inv_m = 1.0 / mass
    i1, i2, i3 = 1.0 / j1, 1.0 / j2, 1.0 / j3
    d1, d2, d3 = j3 - j2, j1 - j3, j2 - j1
    mx, my, mz = wrench[3:].tolist()

    def rhs(px, py, pz, r0, r1, r2, r3, r4, r5, r6, r7, r8, vx, vy, vz, wx, wy, wz):  # an Rhs
        Fx, Fy, Fz = e0, e1, e2
        Tx, Ty, Tz = mx, my, mz
        ox = r0 * wx + r1 * wy + r2 * wz  # world angular velocity R w
        oy = r3 * wx + r4 * wy + r5 * wz
        oz = r6 * wx + r7 * wy + r8 * wz
        for (
            b0, b1, b2, q0, q1, q2,
            k00, k01, k02, k10, k11, k12, k20, k21, k22,
            c00, c01, c02, c10, c11, c12, c20, c21, c22,
        ) in contacts:  # fmt: skip
            lx = r0 * q0 + r1 * q1 + r2 * q2  # R ρ_i (lever arm, world)
            ly = r3 * q0 + r4 * q1 + r5 * q2
            lz = r6 * q0 + r7 * q1 + r8 * q2
            dx, dy, dz = px + lx, py + ly, pz + lz  # x_i (the anchor is folded into b)
            sx = vx + oy * lz - oz * ly  # ẋ_i = v + ω × Rρ_i
            sy = vy + oz * lx - ox * lz
            sz = vz + ox * ly - oy * lx
            gx = b0 - (k00 * dx + k01 * dy + k02 * dz) - (c00 * sx + c01 * sy + c02 * sz)
            gy = b1 - (k10 * dx + k11 * dy + k12 * dz) - (c10 * sx + c11 * sy + c12 * sz)
            gz = b2 - (k20 * dx + k21 * dy + k22 * dz) - (c20 * sx + c21 * sy + c22 * sz)
            Fx += gx
            Fy += gy
            Fz += gz
            Tx += ly * gz - lz * gy
            Ty += lz * gx - lx * gz
            Tz += lx * gy - ly * gx
        tx = r0 * Tx + r3 * Ty + r6 * Tz  # body torque Rᵀ τ
        ty = r1 * Tx + r4 * Ty + r7 * Tz
        tz = r2 * Tx + r5 * Ty + r8 * Tz
        # Newton, and Euler's equations about the principal axes: J ẇ = τ_b − w × J w
        return (Fx * inv_m, Fy * inv_m, Fz * inv_m,
                (tx - d1 * wy * wz) * i1, (ty - d2 * wz * wx) * i2, (tz - d3 * wx * wy) * i3)  # fmt: skip

    return rhs


def planar_rhs(rhs: Rhs) -> Rhs:
    r"""The right-hand side of planar motion: ``rhs`` with the out-of-plane accelerations removed.

    The plane is z = 0 and the body frame is the object frame (body z = world z): the object
    translates along x, y and turns about z. The constraint forces of planar motion cancel
    :math:`a_z`, :math:`\dot w_x`, :math:`\dot w_y`; about z, :math:`J_{zz}\dot w_z = \tau_z`
    holds for any inertia (:math:`(w\times Jw)_z = 0` for w along z), so ``rhs`` must be built
    with the moments (J_xx, J_yy, J_zz) of the object frame (only J_zz is used).
    """

    def flat(px, py, pz, r0, r1, r2, r3, r4, r5, r6, r7, r8, vx, vy, vz, wx, wy, wz):  # an Rhs
        ax, ay, _, _, _, bz = rhs(
            px, py, pz, r0, r1, r2, r3, r4, r5, r6, r7, r8, vx, vy, vz, wx, wy, wz
        )
        return (ax, ay, 0.0, 0.0, 0.0, bz)

    return flat
