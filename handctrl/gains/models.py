r"""The contact models of :func:`~handctrl.gain_bounds`: each computes the same window —
Liapunov lower bound, per-contact contact-stability limits, the translational limit and the
paper's closed forms — from its own description of the contacts.

``"point"``
    The paper (eqs. 61–80): finger springs glued to the contact points, forces fixed in space
    (:mod:`handctrl.gains.liapunov`, :mod:`handctrl.gains.contact`). Weights: scalars or 3×3
    Cartesian stiffness shapes; a 6×6 fingertip stiffness enters as its translational stiffness
    with the finger's rotation relaxed, :math:`W_{tt} - W_{tr}W_{rr}^+W_{rt}` (a point contact
    transmits no moment; the r → 0 limit of the rolling model).
``"rolling"``
    Rigid pads rolling without slipping on the curved surface, driven by the full 6×6 fingertip
    stiffness at a control point (:mod:`handctrl.gains.rolling`, :mod:`handctrl.gains.rolling_bounds`;
    :class:`~handctrl.gains.Pads` describes them).
``"soft"``
    Point contacts with torsional friction :math:`|\tau_n| \le \gamma f_n`: the spin about each
    normal is locked, so the fingers' rotational stiffness about the normals acts on the object
    (a two-finger pinch no longer spins freely about its axis); the rolling machinery with r = 0.

The dynamic upper bound (:mod:`handctrl.gains.dynamic`) is available to every model.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from handctrl._validation import FloatArray, as_float_array, as_gains, as_per_contact
from handctrl.errors import GraspError
from handctrl.gains.contact import (
    contact_limits,
    matrix_translational_limits,
    paper_bounds_79_80,
    translational_limits,
)
from handctrl.gains.liapunov import LowerBound, stabilizing_gain
from handctrl.gains.pads import check_stiffness6, contact_kinematics
from handctrl.gains.rolling_bounds import (
    RollingGrasp,
    rolling_contact_limits,
    rolling_lower_bound,
)
from handctrl.planning.grasp import Grasp

__all__ = [
    "CONTACT_MODELS",
    "ModelBounds",
    "model_bounds",
    "model_weights",
    "paper_bounds",
    "relaxed_translation",
]

#: The contact models of :func:`~handctrl.gain_bounds` (module doc).
CONTACT_MODELS = ("point", "rolling", "soft")


class ModelBounds(NamedTuple):
    """What a contact model gives :func:`~handctrl.gain_bounds` (module doc)."""

    lower: LowerBound
    contact_lower: FloatArray  # (n,) least contact-stable gain of each contact [N/m]
    contact_upper: FloatArray  # (n,) largest [N/m]
    translation: FloatArray  # (n,) the limits for the translation alone [N/m]
    method: str  # how the upper limits were found
    asymmetry: float  # |K − Kᵀ| / |K| of the object's stiffness at the lower bound
    weights: FloatArray  # the weights the model used: (n,), (n, 3, 3) or (n, 6, 6)
    model: RollingGrasp | None  # the rolling/soft model (None for "point")


def relaxed_translation(W: FloatArray) -> FloatArray:
    r"""The translational stiffness of 6×6 fingertip stiffnesses (n, 6, 6) with the rotation
    relaxed, :math:`W_{tt} - W_{tr}W_{rr}^+W_{rt}` (n, 3, 3) (symmetric PSD for symmetric PSD W).
    """
    tt, tr, rr = W[:, :3, :3], W[:, :3, 3:], W[:, 3:, 3:]
    out: FloatArray = tt - tr @ np.linalg.pinv(rr, rcond=1e-12, hermitian=True) @ np.swapaxes(
        tr, 1, 2
    )
    return 0.5 * (out + np.swapaxes(out, 1, 2))


def model_weights(weights: Any, n: int, model: str) -> FloatArray:
    r"""The weights of a model, validated: ``None`` (k_pi = k_p), a scalar or (n,) > 0, (3, 3) or
    (n, 3, 3) symmetric PSD, or (6, 6) or (n, 6, 6) symmetric PSD fingertip stiffness shapes
    ([translation; rotation] at the control point). The point model keeps (n,) and (n, 3, 3)
    (6×6 relaxed, :func:`relaxed_translation`); the pad models always get (n, 6, 6) (scalars and
    3×3 as the translational block: a pad free to rotate).
    """
    if weights is None:
        w: FloatArray = np.ones(n)
    else:
        arr = as_float_array("weights", weights)
        if arr.shape[-2:] == (6, 6) and arr.ndim in (2, 3):
            W6 = np.broadcast_to(arr, (n, 6, 6)) if arr.ndim == 2 else arr
            if W6.shape != (n, 6, 6):
                raise GraspError("weights", f"(6, 6) or ({n}, 6, 6)", f"shape {arr.shape}")
            check_stiffness6("weights", W6)
            W6 = 0.5 * (W6 + np.swapaxes(W6, 1, 2))
            return relaxed_translation(W6) if model == "point" else np.array(W6)
        w = as_gains("weights", weights, n, strict=np.ndim(weights) <= 1)
    if model == "point":
        return w
    out = np.zeros((n, 6, 6))
    out[:, :3, :3] = w[:, None, None] * np.eye(3) if w.ndim == 1 else w
    return out


def paper_bounds(
    f: FloatArray,
    n: FloatArray,
    mu: FloatArray,
    w: FloatArray,
    d: float,
    parts: tuple[FloatArray, FloatArray] | None = None,
) -> tuple[float, float]:
    """The paper's (79), (80) for weights (n,), or matrices (n, 3, 3): (79) with the largest
    eigenvalue of each W_i (still sufficient), (80) with the least (still necessary; inf where
    a W_i is singular). 6×6 weights: their translational blocks (the paper's point model).
    """
    if w.ndim == 1:
        return paper_bounds_79_80(f, n, mu, w, d, parts)
    lam = np.linalg.eigvalsh(w[:, :3, :3]).astype(np.float64)
    sufficient, _ = paper_bounds_79_80(f, n, mu, lam[:, -1], d)
    floor = lam[:, 0]
    live = floor > 1e-12 * max(float(lam[:, -1].max()), 1e-300)
    if not np.any(live):
        return sufficient, np.inf
    _, necessary = paper_bounds_79_80(f[live], n[live], mu[live], floor[live], d)
    return sufficient, necessary


def _point(
    grasp: Grasp,
    f: FloatArray,
    w: FloatArray,
    sym_k: FloatArray,
    L0: float,
    sigma: float,
    d: float,
    theta: float,
    planar: bool,
    k_nat: float,
    cone_margins: FloatArray,
    lower: LowerBound | None,
) -> ModelBounds:
    """The paper's model (module doc); ``lower``: the Liapunov bound if already known."""
    p, nrm, mu = grasp.points, grasp.normals, grasp.mu
    lb = stabilizing_gain(p, sym_k, w, planar, L0, sigma) if lower is None else lower
    c_lo, c_hi = contact_limits(grasp, f, w, d, theta, planar, k_nat, cone_margins)
    if theta == 0.0:  # then c_hi is the translational limit
        trans = c_hi
    elif w.ndim == 1:
        trans = translational_limits(f, nrm, mu, w, d, cone_margins)
    else:
        trans = matrix_translational_limits(f, nrm, mu, w, d, planar)
    method = (
        "none"
        if d == 0.0 and theta == 0.0
        else "exact"
        if theta == 0.0
        else "certified"
        if w.ndim == 1
        else "sampled"
    )
    return ModelBounds(lb, c_lo, c_hi, trans, method, 0.0, w, None)


def _pads(
    grasp: Grasp,
    f: FloatArray,
    W: FloatArray,
    model: str,
    pads: Any,
    torsions: Any,
    sigma: float,
    d: float,
    theta: float,
    planar: bool,
    k_nat: float,
) -> ModelBounds:
    """The rolling and soft models (module doc)."""
    n = grasp.n
    if pads is None:
        raise GraspError(
            "pads",
            f"a handctrl.gains.Pads for contact_model={model!r} (pad radii, the object's "
            "curvature at the contacts, the control point"
            + (", the torsional friction" if model == "soft" else "")
            + "), e.g. shape.pads(points, radius=0.012)",
            "None",
        )
    kin = contact_kinematics(pads, grasp.normals, n, point_contacts=model == "soft")
    tau = None
    if torsions is not None:
        if kin.gamma is None:
            raise GraspError(
                "torsions",
                "no torsions for hard contacts (give pads.torsional_friction)",
                "torsions",
            )
        tau = as_per_contact("torsions", torsions, n, minimum=None)
    rg = RollingGrasp.create(grasp.points, grasp.normals, f, grasp.mu, kin, W, tau, planar)
    lb, asym = rolling_lower_bound(rg, k_nat, sigma)
    k_from = lb.gain if np.isfinite(lb.gain) else 1e-3 * k_nat
    c_lo, c_hi = rolling_contact_limits(rg, d, theta, k_from, k_nat)
    trans = c_hi if theta == 0.0 else rolling_contact_limits(rg, d, 0.0, k_from, k_nat)[1]
    method = "none" if d == 0.0 and theta == 0.0 else "linearised"
    return ModelBounds(lb, c_lo, c_hi, trans, method, asym, W, rg)


def model_bounds(
    model: str,
    grasp: Grasp,
    f: FloatArray,
    w: FloatArray,
    pads: Any,
    torsions: Any,
    sym_k: FloatArray,
    L0: float,
    sigma: float,
    d: float,
    theta: float,
    planar: bool,
    k_nat: float,
    cone_margins: FloatArray,
    lower: LowerBound | None = None,
) -> ModelBounds:
    """The :class:`ModelBounds` of ``model`` (one of :data:`CONTACT_MODELS`, checked by the
    caller) for the planned forces ``f`` (n, 3), the weights ``w`` of :func:`model_weights` and
    the disturbance (d [m], θ [rad]); ``lower``: the point model's Liapunov bound if already known.
    """
    if model == "point":
        if torsions is not None and grasp.torsional_friction is None:
            raise GraspError(
                "torsions", "no torsions for the point model (use contact_model='soft')", "torsions"
            )
        return _point(grasp, f, w, sym_k, L0, sigma, d, theta, planar, k_nat, cone_margins, lower)
    return _pads(grasp, f, w, model, pads, torsions, sigma, d, theta, planar, k_nat)
