r"""Independent NONLINEAR static model of an object held by rolling spherical pads (test helper).

Written separately from handctrl.gains.rolling (it imports nothing from handctrl): its own shapes (closest-point
projection from an implicit or explicit surface; no curvature anywhere), its own rotations, and
no linearisation.  For a finite object displacement, the object is moved along the straight path
q(s) = s q, s in [0, 1], in `steps` steps; in each step, each pad's new pose (centre c, rotation
R_p) is found by Newton-type root finding (scipy) from

  * contact: the distance from the pad centre to the object's surface equals r;
  * no slip: over the step the motion of the pad relative to the object is a rotation about an
    axis through the midpoint m of the old and new contact points, i.e. the tangential part (w.r.t.
    the mid normal) of (dR m + dt - m) vanishes, dR, dt the relative pose change in object frame
    (a consistent, second-order one-step discretisation of "the relative velocity of the material
    points at the contact is zero"); soft contacts also have no relative spin (log(dR).n = 0);
  * pad equilibrium (massless pad): the finger's wrench on the pad has no moment about the current
    contact point (hard contact; soft: no tangential moment).

The finger's wrench on the pad at the control point x is the nonlinear law
F = f - K_tt e_x - K_tr e_r, M = m0 - K_rt e_x - K_rr e_r (moment about x), with e_x = x - x0 and
e_r = log(R_p) (pads start with R_p = I), f and m0 constant in space, m0 = (rho - x0) x f + tau n.
The object wrench is sum_i (F_i, (p_i - O) x F_i + tau_i n_i) about the current centre of mass.

The 'glued' model (the paper's): pads rigidly fixed to the object, same finger law.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import root


def hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def expso3(w):
    th = np.linalg.norm(w)
    W = hat(w)
    if th < 1e-6:
        a = 1 - th**2 / 6 + th**4 / 120
        b = 0.5 - th**2 / 24 + th**4 / 720
    else:
        a, b = np.sin(th) / th, (1 - np.cos(th)) / th**2
    return np.eye(3) + a * W + b * W @ W


def logso3(R):
    c = np.clip(0.5 * (np.trace(R) - 1), -1.0, 1.0)
    th = np.arccos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-6:
        return 0.5 * (1 + th**2 / 6 + 7 * th**4 / 360) * v
    return th / (2 * np.sin(th)) * v


def _unit(v):
    return v / np.linalg.norm(v)


def _tangents(n):
    ref = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    t1 = _unit(ref - ref.dot(n) * n)
    return np.stack([t1, np.cross(n, t1)], axis=1)


# ---------------------------------------------------------------- shapes: closest point + normal
class NLSphere:
    def __init__(self, R):
        self.R = R

    def project(self, x):
        e = _unit(x)
        return self.R * e, -e


class NLBox:
    def __init__(self, h):
        self.h = np.asarray(h, float)

    def project(self, x):
        pc = np.clip(x, -self.h, self.h)
        return pc, -_unit(x - pc)


class NLCircularCylinder:
    def __init__(self, R):
        self.R = R

    def project(self, x):
        e = _unit(np.array([x[0], x[1], 0.0]))
        return np.array([self.R * e[0], self.R * e[1], x[2]]), -e


class NLSuperellipsePrism:
    """(|x|/a)^m + (|y|/b)^m = 1 along z; closest point by Newton on the Lagrange conditions
    P + lam grad g(P) = X, g(P) = 0 (implicit function only)."""

    def __init__(self, a, b, m):
        self.a, self.b, self.m = a, b, m

    def _g(self, P):
        a, b, m = self.a, self.b, self.m
        X, Y = abs(P[0]) / a, abs(P[1]) / b
        sx, sy = np.sign(P[0]), np.sign(P[1])
        g = X**m + Y**m - 1
        gr = np.array([m / a * sx * X ** (m - 1), m / b * sy * Y ** (m - 1)])
        H = np.diag([m * (m - 1) / a**2 * X ** (m - 2), m * (m - 1) / b**2 * Y ** (m - 2)])
        return g, gr, H

    def project(self, x):
        Xp = np.array(x[:2], float)
        s = ((abs(Xp[0]) / self.a) ** self.m + (abs(Xp[1]) / self.b) ** self.m) ** (-1 / self.m)
        P = s * Xp
        g, gr, H = self._g(P)
        lam = np.linalg.norm(Xp - P) / np.linalg.norm(gr)
        for _ in range(60):
            g, gr, H = self._g(P)
            F = np.r_[P + lam * gr - Xp, g]
            J = np.zeros((3, 3))
            J[:2, :2] = np.eye(2) + lam * H
            J[:2, 2] = gr
            J[2, :2] = gr
            d = np.linalg.solve(J, -F)
            P, lam = P + d[:2], lam + d[2]
            if np.abs(d[:2]).max() < 1e-17 * max(self.a, self.b) and abs(d[2]) < 1e-16 * (
                abs(lam) + 1e-30
            ):
                break
        g, gr, H = self._g(P)
        nn = -gr / np.linalg.norm(gr)
        return np.array([P[0], P[1], x[2]]), np.array([nn[0], nn[1], 0.0])

    def normal_at(self, p):
        return self.project(p)[1]


def _normal_at(shape, rho, r):
    """Inward normal at a surface point rho, from the shape's own projection."""
    if hasattr(shape, "normal_at"):
        return shape.normal_at(rho)
    if isinstance(shape, NLBox):
        k = np.argmax(np.abs(rho) / shape.h)
        n = np.zeros(3)
        n[k] = -np.sign(rho[k])
        return n
    return shape.project(rho * 1.0001 if np.linalg.norm(rho) > 0 else rho)[1]


# ---------------------------------------------------------------- the nonlinear grasp
class NonlinearGrasp:
    """Object + rolling spherical pads + nonlinear finger springs (see module docstring).

    shape: an NL* shape; points (n,3) nominal contacts rho_i; radii (n,); forces (n,3);
    K (n,6,6) finger stiffness at the control point; control 'centre' | 'contact' | 'tracking' |
    (n,3) offsets from the pad centre (point fixed to the pad); soft, torsion (n,) as rolling.py;
    glued: pads rigidly fixed to the object (the paper's model)."""

    def __init__(
        self,
        shape,
        points,
        radii,
        forces,
        K,
        control="centre",
        soft=False,
        torsion=None,
        glued=False,
        steps=2,
        select_spin=False,
        constraints=None,
        spin=None,
    ):
        self.shape = shape
        self.rho = np.asarray(points, float)
        n = len(self.rho)
        self.r = np.broadcast_to(np.asarray(radii, float), (n,)).copy()
        self.f = np.asarray(forces, float)
        self.K = np.asarray(K, float)
        self.soft, self.glued, self.steps = soft, glued, steps
        # select_spin: a free pad whose spin loads nothing (pad driven at its centre, no rotational
        # stiffness) has a family of equilibria; pick the one without relative spin and check
        # afterwards that the spin moment vanishes (else the problem is really indeterminate)
        self.select_spin = select_spin
        # constraints: per finger (6, c) wrenches it holds rigidly (N^T e = 0, reaction N lam)
        self.N = (
            [np.zeros((6, 0))] * n if constraints is None else [np.asarray(c) for c in constraints]
        )
        self.tau = np.zeros(n) if torsion is None else np.broadcast_to(torsion, (n,)).astype(float)
        self.kt = np.zeros(n) if spin is None else np.broadcast_to(spin, (n,)).astype(float)
        self.extra = np.zeros((n, 6))  # an extra wrench (force, moment) of each finger at x_i
        self.L = float(np.max(np.linalg.norm(self.rho, axis=1)))
        self.n0 = np.array([_normal_at(shape, p, r) for p, r in zip(self.rho, self.r, strict=True)])
        self.c0 = self.rho - self.r[:, None] * self.n0
        self.tracking = isinstance(control, str) and control == "tracking"
        if isinstance(control, str):
            if control in ("centre", "center", "tracking"):
                s0 = np.zeros((n, 3))
            elif control == "contact":
                s0 = self.r[:, None] * self.n0
            else:
                raise ValueError(control)
        else:
            s0 = np.asarray(control, float)
        self.s0 = s0
        self.x0 = self.rho.copy() if self.tracking else self.c0 + s0
        self.m0 = np.cross(self.rho - self.x0, self.f) + self.tau[:, None] * self.n0
        for p, c, r in zip(self.rho, self.c0, self.r, strict=True):  # nominal pose is consistent
            pc, _ = shape.project(c) if r > 0 else (p, None)
            if np.linalg.norm(pc - p) > 1e-9 * self.L:
                raise ValueError("nominal contact not on the surface")

    # finger law at the control point
    def _finger(self, i, x, Rp, lam=None):
        e = np.r_[x - self.x0[i], logso3(Rp)]
        w = -self.K[i] @ e
        if lam is not None and lam.size:
            w = w + self.N[i] @ lam
        w = w + self.extra[i]
        return self.f[i] + w[:3], self.m0[i] + w[3:]

    def _residual(self, i, z, pose1, pose0, prev):
        p1, R1 = pose1
        p0, R0 = pose0
        c_prev, Rp_prev, rc_prev, n_prev, sigma_prev = prev
        L, r = self.L, self.r[i]
        c = c_prev + L * z[:3]
        Rp = expso3(z[3:]) @ Rp_prev
        c_obj = R1.T @ (c - p1)
        rc, nobj = self.shape.project(c_obj)
        res1 = ((-nobj) @ (c_obj - rc) - r) / L
        dR = (R1.T @ Rp) @ (R0.T @ Rp_prev).T
        dt = c_obj - dR @ (R0.T @ (c_prev - p0))
        m = 0.5 * (rc_prev + rc)
        nm = _unit(n_prev + nobj)
        v = dR @ m + dt - m
        res2 = _tangents(nm).T @ v / L
        pc = p1 + R1 @ rc
        nw = R1 @ nobj
        x = pc if self.tracking else c + Rp @ self.s0[i]
        fs = max(np.linalg.norm(self.f[i]), 1e-12)
        lam = fs * np.asarray(z[6:])
        F, M = self._finger(i, x, Rp, lam)
        Mpc = M + np.cross(x - pc, F)
        ms = fs * L
        spin = self.soft or self.select_spin
        sigma = sigma_prev + logso3(dR) @ nm  # the pad's spin on the object
        if self.kt[i] > 0 and not spin:
            res3 = np.r_[_tangents(nw).T @ Mpc / ms, (nw @ Mpc - self.kt[i] * sigma) / ms]
        else:
            res3 = np.r_[_tangents(nw).T @ Mpc / ms, logso3(dR) @ nm] if spin else Mpc / ms
        e = np.r_[(x - self.x0[i]) / L, logso3(Rp)]
        S = np.r_[[L] * 3, [1.0] * 3]
        res4 = (self.N[i] * S[:, None]).T @ e  # N^T e, every row in m
        return np.r_[res1, res2, res3, res4 / L], (c, Rp, rc, nobj, pc, nw, F, Mpc, sigma)

    def solve(self, q):
        """Pad states after moving the object by q = (dx, theta) along the straight path.

        Returns dict with object pose, contact points pc (n,3) world, normals nw (n,3) world,
        contact forces F (n,3) on the object, torsion tau (n,), and the object wrench W (6,)
        (force, moment about the current centre of mass)."""
        q = np.asarray(q, float)
        n = len(self.rho)
        if self.glued:
            p1, R1 = q[:3], expso3(q[3:])
            Fs, pcs, nws, taus = [], [], [], []
            W = np.zeros(6)
            for i in range(n):
                x = p1 + R1 @ self.x0[i]
                F, M = self._finger(i, x, R1)
                W[:3] += F
                W[3:] += M + np.cross(x - p1, F)
                Fs.append(F)
                pcs.append(p1 + R1 @ self.rho[i])
                nws.append(R1 @ self.n0[i])
                taus.append(0.0)
            return {
                "W": W,
                "F": np.array(Fs),
                "pc": np.array(pcs),
                "nw": np.array(nws),
                "tau": np.array(taus),
            }
        state = [
            (self.c0[i].copy(), np.eye(3), self.rho[i].copy(), self.n0[i].copy(), 0.0)
            for i in range(n)
        ]
        pose0 = (np.zeros(3), np.eye(3))
        out = [None] * n
        state_z = [None] * n
        for k in range(1, self.steps + 1):
            s = k / self.steps
            pose1 = (s * q[:3], expso3(s * q[3:]))
            for i in range(n):

                def fun(z, i=i, pose1=pose1, pose0=pose0):
                    return self._residual(i, z, pose1, pose0, state[i])[0]

                nz = 6 + self.N[i].shape[1]
                z0 = np.zeros(nz) if state_z[i] is None else state_z[i]
                sol = root(fun, z0, method="hybr", options={"xtol": 1e-15})
                z = sol.x
                # Newton polish with a central-difference Jacobian
                for _ in range(8):
                    r0 = fun(z)
                    if np.abs(r0).max() < 1e-15:
                        break
                    J = np.empty((nz, nz))
                    for j in range(nz):
                        h = np.zeros(nz)
                        h[j] = 1e-7
                        J[:, j] = (fun(z + h) - fun(z - h)) / 2e-7
                    # min-norm Gauss-Newton step: also for a free pad spin (rank-deficient J)
                    z = z - np.linalg.lstsq(J, r0, rcond=1e-10)[0]
                res, st = self._residual(i, z, pose1, pose0, state[i])
                if np.abs(res).max() > 1e-11:
                    raise RuntimeError(f"pad {i}: no convergence, residual {np.abs(res).max():.2e}")
                c, Rp, rc, nobj, pc, nw, F, Mpc, sigma = st
                if self.select_spin and not self.soft:
                    ms = max(np.linalg.norm(self.f[i]) * self.L, 1e-12)
                    if abs(nw @ Mpc) > 1e-10 * ms:
                        raise RuntimeError(f"pad {i}: spin indeterminate and loaded")
                state[i] = (c, Rp, rc, nobj, sigma)
                state_z[i] = np.r_[np.zeros(6), z[6:]]
                elastic = self.kt[i] > 0 and not self.soft
                out[i] = (pc, nw, F, (nw @ Mpc) if self.soft or elastic else 0.0)
            pose0 = pose1
        p1, R1 = pose0
        W = np.zeros(6)
        for pc, nw, F, tau in out:
            W[:3] += F
            W[3:] += np.cross(pc - p1, F) + tau * nw
        return {
            "W": W,
            "F": np.array([o[2] for o in out]),
            "pc": np.array([o[0] for o in out]),
            "nw": np.array([o[1] for o in out]),
            "tau": np.array([o[3] for o in out]),
        }


def fd_jacobian(fun, L, eps=(2e-3, 1e-3)):
    """Central finite differences of fun(q) (any array) w.r.t. q = (dx, theta), with translations
    scaled by L, Richardson-extrapolated over the two step sizes.  Returns d fun / d q with the
    q index last, in unscaled units (per m, per rad)."""
    cols = []
    for j in range(6):
        sc = L if j < 3 else 1.0
        D = []
        for e in eps:
            dq = np.zeros(6)
            dq[j] = e * sc
            D.append((np.asarray(fun(dq)) - np.asarray(fun(-dq))) / (2 * e * sc))
        r = (eps[0] / eps[1]) ** 2
        cols.append((r * D[1] - D[0]) / (r - 1))
    return np.stack(cols, axis=-1)
