r"""The linearised closed loop of eq. 62 and its verdict: stable, unstable or marginal.

Under the control law (61), :math:`\Delta f_i = -k_{pi}\Delta x_i - k_{vi}\Delta\dot x_i` with
:math:`\Delta x_i = \Delta x + \theta\times\rho_i`, the object obeys (eq. 62)

.. math:: M\ddot q + D\dot q + K q = 0,\qquad q = (\Delta x, \theta),\qquad
   M = \operatorname{diag}(mI, J),\quad D = \sum_i G_i^T D_i G_i,\quad
   K = \operatorname{diag}(0, K_f) + \sum_i G_i^T K_i G_i,

with :math:`G_i = [I, -\Omega(\rho_i)]`, the finger stiffness/damping :math:`K_i = k_{pi}` (or a
3×3 matrix) and :math:`D_i = k_{vi}`, and :math:`K_f` the stiffness tensor of the forces (eq. 3;
symmetric at moment equilibrium). The matrices are :func:`handctrl.gains.object_matrices`. The
verdict reads the eigenvalues λ of the first-order system
:math:`\dot z = \begin{bmatrix}0 & I\\ -M^{-1}K & -M^{-1}D\end{bmatrix} z`:
``"stable"`` when every Re λ < −tol·max|λ|, ``"unstable"`` when one Re λ > tol·max|λ|,
``"marginal"`` otherwise (undamped modes, or a zero stiffness eigenvalue as at
the lower gain bound exactly). It is the linearisation of the rigid-body model of
:func:`handctrl.sim.simulate` about the nominal pose (checked by finite differences in the tests).

Planar problems (``planar``, §5 of the paper: the object moves in its plane) keep the degrees of
freedom q = (Δx, Δy, θ_z) only (:data:`PLANAR_DOFS`): the verdict reads the 6 eigenvalues of the
reduced system :math:`M_r\ddot q_r + D_r\dot q_r + K_r q_r = 0`, the rows and columns
:data:`PLANAR_DOFS` of M, D, K (the constraint of planar motion removes the others).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from handctrl._validation import FloatArray, as_scalar
from handctrl.gains.damping import damping_ratio, object_matrices
from handctrl.sim.inputs import resolve_inputs
from handctrl.theory.stability import stiffness_tensor

__all__ = ["PLANAR_DOFS", "LinearModel", "LinearVerdict", "linear_model"]

LinearVerdict = Literal["stable", "unstable", "marginal"]

#: The degrees of freedom of planar motion in q = (Δx, θ): x, y translation and rotation about z.
PLANAR_DOFS = (0, 1, 5)


@dataclass(frozen=True, eq=False)
class LinearModel:
    r"""The linearised closed loop :math:`M\ddot q + D\dot q + K q = 0` of eq. 62, q = (Δx, θ).

    Attributes
    ----------
    M, D, K
        Mass, damping and stiffness matrices (6, 6) [kg, kg·m²], [N·s/m…], [N/m…] (all six
        degrees of freedom, also for planar problems).
    eigenvalues
        The 12 eigenvalues of the first-order system [1/s] (6 for planar motion: the degrees of
        freedom :data:`PLANAR_DOFS`), complex, by decreasing real part.
    verdict
        ``"stable"``, ``"unstable"`` or ``"marginal"`` (module doc).
    growth_rate
        The largest real part of the eigenvalues [1/s] (> 0: the disturbance grows like
        :math:`e^{\text{growth\_rate}\,t}`).
    stiffness_eigenvalues
        Eigenvalues of sym K (6,) ((3,) for planar motion), ascending: a negative one is an
        unstable direction.
    damping_ratio
        Least damping ratio −Re λ/|λ| over the oscillatory modes (1 if none).
    tol
        Relative tolerance of the verdict.
    planar
        Whether the motion is planar (the verdict is that of the reduced system).
    """

    M: FloatArray
    D: FloatArray
    K: FloatArray
    eigenvalues: np.ndarray
    verdict: LinearVerdict
    growth_rate: float
    stiffness_eigenvalues: FloatArray
    damping_ratio: float
    tol: float
    planar: bool = False

    @property
    def dofs(self) -> tuple[int, ...]:
        """The degrees of freedom of q = (Δx, θ) that move: all six, or :data:`PLANAR_DOFS`."""
        return PLANAR_DOFS if self.planar else tuple(range(6))

    @property
    def stable(self) -> bool:
        """Whether the verdict is ``"stable"``."""
        return self.verdict == "stable"

    @property
    def time_constant(self) -> float:
        """1/|growth_rate| [s]: the time in which the slowest mode grows or decays by e."""
        g = abs(self.growth_rate)
        return float("inf") if g == 0.0 else 1.0 / g

    @property
    def unstable_direction(self) -> FloatArray:
        """Unit eigenvector (6,) of the least eigenvalue of sym K: (Δx, θ) of the weakest mode
        (among the planar degrees of freedom for planar motion).
        """
        idx = list(self.dofs)
        Kr = self.K[np.ix_(idx, idx)]
        _, U = np.linalg.eigh(0.5 * (Kr + Kr.T))
        v: FloatArray = np.zeros(6)
        v[idx] = U[:, 0]
        return v


def linear_model(
    plan_or_grasp: Any,
    *,
    forces: Any = None,
    kp: Any = None,
    kv: Any = None,
    mass: Any = None,
    inertia: Any = None,
    planar: Any = None,
    tol: float = 1e-9,
) -> LinearModel:
    r"""The linear model of eq. 62 for a plan (or a grasp, forces and gains) and its verdict.

    Parameters
    ----------
    plan_or_grasp, forces, kp, kv, mass, inertia, planar
        As for :func:`~handctrl.sim.resolve_inputs` (gains: scalar, (n,) or (n, 3, 3); planar
        motion by default when the plan is planar); a :class:`~handctrl.sim.SimInputs` is taken
        as it is.
    tol
        The relative tolerance of the verdict (module doc).

    Returns
    -------
    LinearModel
        The matrices M, D, K of eq. 62, the eigenvalues and the verdict.
    """
    tol = as_scalar("tol", tol, minimum=0.0)
    inp = resolve_inputs(
        plan_or_grasp, forces=forces, kp=kp, kv=kv, mass=mass, inertia=inertia, planar=planar
    )
    p = inp.grasp.points
    Kf = stiffness_tensor(p, inp.forces)
    M, _, K = object_matrices(inp.grasp, p, Kf, inp.kp, 1.0)
    _, D, _ = object_matrices(inp.grasp, p, np.zeros((3, 3)), inp.kv, 1.0)
    idx = np.ix_(PLANAR_DOFS, PLANAR_DOFS) if inp.planar else np.ix_(range(6), range(6))
    Mr, Dr, Kr = M[idx], D[idx], K[idx]
    m = len(Mr)
    Minv = np.linalg.inv(Mr)
    A = np.block([[np.zeros((m, m)), np.eye(m)], [-Minv @ Kr, -Minv @ Dr]])
    lam = np.linalg.eigvals(A)
    lam = lam[np.argsort(-lam.real, kind="stable")]
    scale = max(float(np.abs(lam).max()), 1e-300)
    growth = float(lam.real.max())
    verdict: LinearVerdict
    if growth > tol * scale:
        verdict = "unstable"
    elif growth < -tol * scale:
        verdict = "stable"
    else:
        verdict = "marginal"
    return LinearModel(
        M=M,
        D=D,
        K=K,
        eigenvalues=lam,
        verdict=verdict,
        growth_rate=growth,
        stiffness_eigenvalues=np.asarray(np.linalg.eigvalsh(0.5 * (Kr + Kr.T)), dtype=np.float64),
        damping_ratio=damping_ratio(Mr, Dr, Kr),
        tol=tol,
        planar=inp.planar,
    )
