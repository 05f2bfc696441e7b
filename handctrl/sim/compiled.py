r"""The compiled path of :mod:`handctrl.sim`: the RKMK4 integrator of :mod:`.integrator` and the
right-hand side of :mod:`.forces` in one Numba kernel (optional extra ``fast``).

The kernel integrates exactly the scheme of :func:`handctrl.sim.integrate` — the classical RK4
tableau on SO(3) × R⁹ with the truncated :math:`\operatorname{dexp}^{-1}` and exact quaternion
exponentials, the norm reset after each step — for the forces of :mod:`handctrl.sim.forces` in
their per-contact form (set-point plus spring at the anchor, :math:`b_i = f_i + K_i a_i`, lever
:math:`R\rho_i`, damper :math:`D_i`), so scalar gains are :math:`K_i = k_i I`. The tests hold it to
the pure-Python path to rounding (``tests/sim/test_compiled.py``); the pure path stays the
reference and the fallback when Numba is not installed.

Numba is imported only when the kernel is first asked for (never by ``import handctrl``); the
kernel is compiled once per machine (``cache=True``: later processes load it in a fraction of a
second). :func:`handctrl.sim.simulate` uses it with ``backend="compiled"``, and with
``backend="auto"`` (the default) when Numba is installed and the run is long enough for it to pay
(:data:`AUTO_STEPS` steps), or the kernel is already loaded in this process.
"""

from __future__ import annotations

import importlib.util
from functools import cache
from typing import Any

import numpy as np

from handctrl._validation import FloatArray
from handctrl.errors import GraspError

__all__ = ["AUTO_STEPS", "BACKENDS", "available", "integrate_compiled", "loaded", "use_compiled"]

#: The integrator backends of :func:`handctrl.sim.simulate`.
BACKENDS = ("auto", "python", "compiled")

#: With ``backend="auto"``, runs of at least this many steps use the compiled kernel.
AUTO_STEPS = 100_000

_KERNEL: list[Any] = []  # the compiled kernel once built (a one-element cache)


def available() -> bool:
    """Whether Numba is installed (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def loaded() -> bool:
    """Whether the kernel is already compiled or loaded in this process."""
    return bool(_KERNEL)


def use_compiled(backend: str, steps: int) -> bool:
    """Whether a run of ``steps`` steps takes the compiled kernel under ``backend``
    (:data:`BACKENDS`; ``"compiled"`` without Numba is a GraspError).
    """
    if backend == "compiled":
        _kernel()
        return True
    return backend == "auto" and available() and (loaded() or steps >= AUTO_STEPS)


@cache
def _kernel() -> Any:
    """The jitted kernel (compiled on first use, cached on disk)."""
    if not available():
        raise GraspError(
            "backend",
            "Numba for the compiled path: pip install 'handctrl[fast]'",
            "'compiled' without numba",
        )
    numba = importlib.import_module("numba")
    jit = numba.njit(cache=True, nogil=True)
    names = globals()
    for name in ("_rhs", "_qexp", "_qmat"):  # the kernel's callees, compiled first
        if not hasattr(names[name], "py_func"):  # not a Numba dispatcher yet
            names[name] = jit(names[name])
    kernel = jit(_integrate)
    _KERNEL.append(kernel)
    return kernel


def integrate_compiled(
    state: FloatArray,
    h: float,
    steps: int,
    B: FloatArray,
    rho: FloatArray,
    K: FloatArray,
    D: FloatArray,
    wrench: FloatArray,
    mass: float,
    moments: FloatArray,
    planar: bool,
) -> FloatArray:
    r"""``steps`` RKMK4 steps from ``state`` (13,): the states after each step (steps, 13).

    Parameters
    ----------
    state
        p (3), q = (x, y, z, w) (4), v (3), body w (3).
    h, steps
        Step [s] and number of steps.
    B, rho, K, D
        Per contact: :math:`f_i + K_i a_i` (n, 3) [N] (world), ρ_i (n, 3) [m] (body), K_i and D_i
        (n, 3, 3) (world).
    wrench
        External force and moment (6,), constant in the world.
    mass, moments
        m [kg] and the body moments (3,) [kg·m²].
    planar
        Remove the out-of-plane accelerations (:func:`handctrl.sim.forces.planar_rhs`).

    Returns
    -------
    FloatArray
        (steps, 13); a state that overflows turns to inf/nan (the caller stops there).
    """
    kernel = _kernel()
    out = np.empty((steps, 13))
    c = np.ascontiguousarray
    j = np.asarray(moments, dtype=np.float64)
    kernel(
        c(state, dtype=np.float64),
        float(h),
        int(steps),
        c(B, dtype=np.float64),
        c(rho, dtype=np.float64),
        c(K, dtype=np.float64).reshape(-1, 9),
        c(D, dtype=np.float64).reshape(-1, 9),
        c(wrench, dtype=np.float64),
        1.0 / float(mass),
        c(1.0 / j),
        np.array([j[2] - j[1], j[0] - j[2], j[1] - j[0]]),
        bool(planar),
        out,
    )
    return out


# -- the kernel (plain Python that Numba compiles; also runs uncompiled in the tests) ---------
def _rhs(
    px: float,
    py: float,
    pz: float,
    R: FloatArray,
    vx: float,
    vy: float,
    vz: float,
    wx: float,
    wy: float,
    wz: float,
    B: FloatArray,
    rho: FloatArray,
    K: FloatArray,
    D: FloatArray,
    wrench: FloatArray,
    inv_m: float,
    inv_j: FloatArray,
    dj: FloatArray,
    planar: bool,
    acc: FloatArray,
) -> None:
    """World linear and body angular accelerations into ``acc`` (6,) (the forces of
    :func:`handctrl.sim.forces.matrix_gain_rhs`).
    """
    Fx, Fy, Fz = wrench[0], wrench[1], wrench[2]
    Tx, Ty, Tz = wrench[3], wrench[4], wrench[5]
    ox = R[0] * wx + R[1] * wy + R[2] * wz  # world angular velocity R w
    oy = R[3] * wx + R[4] * wy + R[5] * wz
    oz = R[6] * wx + R[7] * wy + R[8] * wz
    for i in range(B.shape[0]):
        q0, q1, q2 = rho[i, 0], rho[i, 1], rho[i, 2]
        lx = R[0] * q0 + R[1] * q1 + R[2] * q2  # R ρ_i
        ly = R[3] * q0 + R[4] * q1 + R[5] * q2
        lz = R[6] * q0 + R[7] * q1 + R[8] * q2
        dx, dy, dz = px + lx, py + ly, pz + lz
        sx = vx + oy * lz - oz * ly  # ẋ_i = v + ω × Rρ_i
        sy = vy + oz * lx - ox * lz
        sz = vz + ox * ly - oy * lx
        k, c = K[i], D[i]
        gx = B[i, 0] - (k[0] * dx + k[1] * dy + k[2] * dz) - (c[0] * sx + c[1] * sy + c[2] * sz)
        gy = B[i, 1] - (k[3] * dx + k[4] * dy + k[5] * dz) - (c[3] * sx + c[4] * sy + c[5] * sz)
        gz = B[i, 2] - (k[6] * dx + k[7] * dy + k[8] * dz) - (c[6] * sx + c[7] * sy + c[8] * sz)
        Fx += gx
        Fy += gy
        Fz += gz
        Tx += ly * gz - lz * gy
        Ty += lz * gx - lx * gz
        Tz += lx * gy - ly * gx
    tx = R[0] * Tx + R[3] * Ty + R[6] * Tz  # body torque Rᵀ τ
    ty = R[1] * Tx + R[4] * Ty + R[7] * Tz
    tz = R[2] * Tx + R[5] * Ty + R[8] * Tz
    acc[0], acc[1], acc[2] = Fx * inv_m, Fy * inv_m, Fz * inv_m
    acc[3] = (tx - dj[0] * wy * wz) * inv_j[0]
    acc[4] = (ty - dj[1] * wz * wx) * inv_j[1]
    acc[5] = (tz - dj[2] * wx * wy) * inv_j[2]
    if planar:
        acc[2] = 0.0
        acc[3] = 0.0
        acc[4] = 0.0


def _qexp(q: FloatArray, sx: float, sy: float, sz: float, out: FloatArray) -> None:
    """The quaternion q ⊗ exp(σ/2) (x, y, z, w) into ``out`` (as in :mod:`.integrator`)."""
    t2 = sx * sx + sy * sy + sz * sz
    if t2 < 1e-10:
        c = 1.0 - t2 / 8.0
        s = 0.5 - t2 / 48.0
    else:
        t = np.sqrt(t2)
        c = np.cos(0.5 * t)
        s = np.sin(0.5 * t) / t
    ex, ey, ez = s * sx, s * sy, s * sz
    qx, qy, qz, qw = q[0], q[1], q[2], q[3]
    out[0] = qw * ex + qx * c + qy * ez - qz * ey
    out[1] = qw * ey - qx * ez + qy * c + qz * ex
    out[2] = qw * ez + qx * ey - qy * ex + qz * c
    out[3] = qw * c - qx * ex - qy * ey - qz * ez


def _qmat(q: FloatArray, R: FloatArray) -> None:
    """R (9,) row-major of the unit quaternion q (x, y, z, w)."""
    x, y, z, w = q[0], q[1], q[2], q[3]
    x2, y2, z2 = x + x, y + y, z + z
    xx, yy, zz = x * x2, y * y2, z * z2
    xy, xz, yz = x * y2, x * z2, y * z2
    wx, wy, wz = w * x2, w * y2, w * z2
    R[0], R[1], R[2] = 1.0 - (yy + zz), xy - wz, xz + wy
    R[3], R[4], R[5] = xy + wz, 1.0 - (xx + zz), yz - wx
    R[6], R[7], R[8] = xz - wy, yz + wx, 1.0 - (xx + yy)


def _integrate(
    state: FloatArray,
    h: float,
    steps: int,
    B: FloatArray,
    rho: FloatArray,
    K: FloatArray,
    D: FloatArray,
    wrench: FloatArray,
    inv_m: float,
    inv_j: FloatArray,
    dj: FloatArray,
    planar: bool,
    out: FloatArray,
) -> None:
    """RKMK4 (module doc of :mod:`handctrl.sim.integrator`), each new state into ``out``."""
    px, py, pz = state[0], state[1], state[2]
    q = state[3:7].copy()
    vx, vy, vz = state[7], state[8], state[9]
    wx, wy, wz = state[10], state[11], state[12]
    hh, h6 = 0.5 * h, h / 6.0
    R, qs, a = np.empty(9), np.empty(4), np.empty((4, 6))
    _qmat(q, R)
    # Stages 2–4 below repeat one pattern on purpose, as in the pure-Python kernel
    # (integrator.py): the RK4 tableau unrolled into floats, so Numba keeps them in registers.
    for n in range(steps):
        _rhs(
            px,
            py,
            pz,
            R,
            vx,
            vy,
            vz,
            wx,
            wy,
            wz,
            B,
            rho,
            K,
            D,
            wrench,
            inv_m,
            inv_j,
            dj,
            planar,
            a[0],
        )
        # stage 2: σ = h/2 · w
        sx, sy, sz = hh * wx, hh * wy, hh * wz
        _qexp(q, sx, sy, sz, qs)
        _qmat(qs, R)
        v2x, v2y, v2z = vx + hh * a[0, 0], vy + hh * a[0, 1], vz + hh * a[0, 2]
        w2x, w2y, w2z = wx + hh * a[0, 3], wy + hh * a[0, 4], wz + hh * a[0, 5]
        _rhs(
            px + hh * vx,
            py + hh * vy,
            pz + hh * vz,
            R,
            v2x,
            v2y,
            v2z,
            w2x,
            w2y,
            w2z,
            B,
            rho,
            K,
            D,
            wrench,
            inv_m,
            inv_j,
            dj,
            planar,
            a[1],
        )
        cx, cy, cz = sy * w2z - sz * w2y, sz * w2x - sx * w2z, sx * w2y - sy * w2x
        k2x = w2x + 0.5 * cx + (sy * cz - sz * cy) / 12.0
        k2y = w2y + 0.5 * cy + (sz * cx - sx * cz) / 12.0
        k2z = w2z + 0.5 * cz + (sx * cy - sy * cx) / 12.0
        # stage 3: σ = h/2 · k2
        sx, sy, sz = hh * k2x, hh * k2y, hh * k2z
        _qexp(q, sx, sy, sz, qs)
        _qmat(qs, R)
        v3x, v3y, v3z = vx + hh * a[1, 0], vy + hh * a[1, 1], vz + hh * a[1, 2]
        w3x, w3y, w3z = wx + hh * a[1, 3], wy + hh * a[1, 4], wz + hh * a[1, 5]
        _rhs(
            px + hh * v2x,
            py + hh * v2y,
            pz + hh * v2z,
            R,
            v3x,
            v3y,
            v3z,
            w3x,
            w3y,
            w3z,
            B,
            rho,
            K,
            D,
            wrench,
            inv_m,
            inv_j,
            dj,
            planar,
            a[2],
        )
        cx, cy, cz = sy * w3z - sz * w3y, sz * w3x - sx * w3z, sx * w3y - sy * w3x
        k3x = w3x + 0.5 * cx + (sy * cz - sz * cy) / 12.0
        k3y = w3y + 0.5 * cy + (sz * cx - sx * cz) / 12.0
        k3z = w3z + 0.5 * cz + (sx * cy - sy * cx) / 12.0
        # stage 4: σ = h · k3
        sx, sy, sz = h * k3x, h * k3y, h * k3z
        _qexp(q, sx, sy, sz, qs)
        _qmat(qs, R)
        v4x, v4y, v4z = vx + h * a[2, 0], vy + h * a[2, 1], vz + h * a[2, 2]
        w4x, w4y, w4z = wx + h * a[2, 3], wy + h * a[2, 4], wz + h * a[2, 5]
        _rhs(
            px + h * v3x,
            py + h * v3y,
            pz + h * v3z,
            R,
            v4x,
            v4y,
            v4z,
            w4x,
            w4y,
            w4z,
            B,
            rho,
            K,
            D,
            wrench,
            inv_m,
            inv_j,
            dj,
            planar,
            a[3],
        )
        cx, cy, cz = sy * w4z - sz * w4y, sz * w4x - sx * w4z, sx * w4y - sy * w4x
        k4x = w4x + 0.5 * cx + (sy * cz - sz * cy) / 12.0
        k4y = w4y + 0.5 * cy + (sz * cx - sx * cz) / 12.0
        k4z = w4z + 0.5 * cz + (sx * cy - sy * cx) / 12.0
        # combine
        _qexp(
            q,
            h6 * (wx + 2.0 * (k2x + k3x) + k4x),
            h6 * (wy + 2.0 * (k2y + k3y) + k4y),
            h6 * (wz + 2.0 * (k2z + k3z) + k4z),
            qs,
        )
        s = 1.0 / np.sqrt(qs[3] * qs[3] + qs[0] * qs[0] + qs[1] * qs[1] + qs[2] * qs[2])
        q[0], q[1], q[2], q[3] = qs[0] * s, qs[1] * s, qs[2] * s, qs[3] * s
        _qmat(q, R)
        px += h6 * (vx + 2.0 * (v2x + v3x) + v4x)
        py += h6 * (vy + 2.0 * (v2y + v3y) + v4y)
        pz += h6 * (vz + 2.0 * (v2z + v3z) + v4z)
        vx += h6 * (a[0, 0] + 2.0 * (a[1, 0] + a[2, 0]) + a[3, 0])
        vy += h6 * (a[0, 1] + 2.0 * (a[1, 1] + a[2, 1]) + a[3, 1])
        vz += h6 * (a[0, 2] + 2.0 * (a[1, 2] + a[2, 2]) + a[3, 2])
        wx += h6 * (a[0, 3] + 2.0 * (a[1, 3] + a[2, 3]) + a[3, 3])
        wy += h6 * (a[0, 4] + 2.0 * (a[1, 4] + a[2, 4]) + a[3, 4])
        wz += h6 * (a[0, 5] + 2.0 * (a[1, 5] + a[2, 5]) + a[3, 5])
        o = out[n]
        o[0], o[1], o[2] = px, py, pz
        o[3], o[4], o[5], o[6] = q[0], q[1], q[2], q[3]
        o[7], o[8], o[9] = vx, vy, vz
        o[10], o[11], o[12] = wx, wy, wz
