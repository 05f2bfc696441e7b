r"""The batch form of :func:`~handctrl.analyze_stability`: L-S-V and verdicts for B grasps at once.

For screening large grasp datasets: every quantity of :class:`~handctrl.StabilityReport` as an
array over the batch, vectorised with numpy and computed in chunks of :data:`BATCH_CHUNK` grasps
so that the temporaries stay bounded for any batch size (``np.memmap`` inputs stream from disk).
The formulas are those of :mod:`handctrl.theory.stability` (eqs. 3, 10–16).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from handctrl._validation import FloatArray, as_bool, as_scalar, as_vectors, same_shape
from handctrl.theory.stability import (
    TINY_SCALE,
    check_planar,
    invariants,
    moment_matrix,
    shifted_verdict,
    stiffness_scale,
    sym_stiffness,
)

__all__ = ["BATCH_CHUNK", "BatchStabilityReport", "analyze_batch"]

#: Grasps per chunk in the batch form: bounds the temporaries (~100 B per 4-contact grasp).
BATCH_CHUNK = 1 << 16


@dataclass(frozen=True)
class BatchStabilityReport:
    """The batch form of :class:`~handctrl.StabilityReport`: every field an array over B grasps."""

    L: FloatArray  # (B,)
    S: FloatArray  # (B,)
    V: FloatArray  # (B,)
    eigenvalues: FloatArray | None  # (B, 3) ascending, or None if not requested
    margin: FloatArray | None  # (B,) least eigenvalue (planar: L), or None
    stable: np.ndarray  # (B,) bool
    asymmetry: FloatArray  # (B,)  ½|Σ ρ_i × f_i| [N·m]
    moment_balanced: np.ndarray  # (B,) bool: asymmetry within tol · scale
    scale: FloatArray  # (B,)  Σ|ρ_i||f_i| [N·m]
    planar: bool
    tol: float

    def __len__(self) -> int:
        return int(self.L.shape[0])


def analyze_batch(
    points: ArrayLike,
    forces: ArrayLike,
    *,
    planar: bool = False,
    tol: float = 1e-9,
    eigenvalues: bool = True,
) -> BatchStabilityReport:
    r"""L-S-V (eqs. 10–12), verdicts (eqs. 14–16) and optionally eigenvalues of B grasps.

    Parameters
    ----------
    points, forces
        (B, n, 3) [m], [N] (``np.memmap`` works: the batch is read chunk by chunk).
    planar
        Judge in-plane rotation only (L ≥ 0).
    tol
        Relative tolerance of the verdicts (as in :func:`~handctrl.analyze_stability`).
    eigenvalues
        Also compute the eigenvalues and margins (``False`` screens faster).
    """
    t = as_scalar("tol", tol, minimum=0.0)
    planar = as_bool("planar", planar)
    want_eig = as_bool("eigenvalues", eigenvalues)
    streamed = isinstance(points, np.memmap) or isinstance(forces, np.memmap)
    p_all: np.ndarray
    f_all: np.ndarray
    if streamed:  # checked chunk by chunk below: never load the whole batch
        p_all, f_all = np.asanyarray(points), np.asanyarray(forces)
        if p_all.ndim != 3 or p_all.shape[-1] != 3:
            as_vectors("points", p_all[:1], batch=True)
    else:
        p_all = as_vectors("points", points, batch=True)
        f_all = as_vectors("forces", forces, batch=True)
    same_shape("points", p_all, "forces", f_all)
    B = p_all.shape[0]
    L = np.empty(B)
    S = np.empty(B)
    V = np.empty(B)
    stable = np.empty(B, dtype=bool)
    asym = np.empty(B)
    scale = np.empty(B)
    eig = np.empty((B, 3)) if want_eig else None
    for lo in range(0, B, BATCH_CHUNK):
        hi = min(lo + BATCH_CHUNK, B)
        if streamed:
            pc = as_vectors("points", p_all[lo:hi], batch=True)
            fc = as_vectors("forces", f_all[lo:hi], batch=True)
        else:
            pc, fc = p_all[lo:hi], f_all[lo:hi]
        if planar:
            check_planar(pc, t)
        M = moment_matrix(pc, fc)
        L[lo:hi], S[lo:hi], V[lo:hi] = invariants(M)
        scale[lo:hi] = stiffness_scale(pc, fc)
        delta = t * scale[lo:hi]
        mx = M[:, 1, 2] - M[:, 2, 1]
        my = M[:, 2, 0] - M[:, 0, 2]
        mz = M[:, 0, 1] - M[:, 1, 0]
        asym[lo:hi] = 0.5 * np.sqrt(mx * mx + my * my + mz * mz)
        if planar:
            stable[lo:hi] = L[lo:hi] >= -delta
        else:
            Ms = 0.5 * (M + M.transpose(0, 2, 1))
            verdict = shifted_verdict(*invariants(Ms), delta)
            tiny = scale[lo:hi] < TINY_SCALE  # judged at unit size (as for one grasp)
            if tiny.any():
                Mt, dt = Ms[tiny], delta[tiny]
                unit = np.maximum(np.abs(Mt).max(axis=(1, 2)), dt)
                unit = np.where(unit > 0.0, unit, 1.0)
                verdict[tiny] = shifted_verdict(*invariants(Mt / unit[:, None, None]), dt / unit)
            stable[lo:hi] = verdict
        if eig is not None:
            eig[lo:hi] = np.linalg.eigvalsh(sym_stiffness(M))
    margin = None
    if eig is not None:
        margin = L.copy() if planar else eig[:, 0].copy()
    return BatchStabilityReport(
        L=L,
        S=S,
        V=V,
        eigenvalues=eig,
        margin=margin,
        stable=stable,
        asymmetry=asym,
        moment_balanced=asym <= t * scale,
        scale=scale,
        planar=planar,
        tol=t,
    )
