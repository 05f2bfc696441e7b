r"""What every closed-loop check starts from: a grasp, its forces and the finger gains, validated.

:func:`resolve_inputs` reads them from a plan (a :class:`~handctrl.GraspPlan` gives the forces and
the gains :math:`k_{pi} = k_p w_i`, :math:`k_{vi} = k_v w_i`; a :class:`~handctrl.ForcePlan` the
forces) or from explicit arguments, which override the plan's. The linear model of eq. 62
(:mod:`.linear`), the rigid-body simulation (:mod:`.rigid_body`) and the report comparing them
(:mod:`.report`) all take what it returns, :class:`SimInputs`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray, as_bool, as_gains, as_vectors, same_shape
from handctrl.errors import GraspError
from handctrl.planning.grasp import Grasp
from handctrl.theory.stability import check_planar

__all__ = ["SimInputs", "resolve_inputs"]


@dataclass(frozen=True, eq=False)
class SimInputs:
    """A grasp, its forces and gains, validated (what :func:`resolve_inputs` returns).

    ``kp`` and ``kv`` are both (n,) [N/m], [N·s/m] or both (n, 3, 3) matrices (world frame).
    ``grasp.mass`` and ``grasp.inertia`` are ``mass`` and ``inertia``. ``planar``: the object
    moves in the xy plane only (translation along x, y and rotation about z; the contact points
    lie in the plane z = 0), as in the planar problems of the paper (§5).
    """

    grasp: Grasp
    forces: FloatArray  # (n, 3) [N]
    kp: FloatArray  # (n,) or (n, 3, 3) [N/m]
    kv: FloatArray  # (n,) or (n, 3, 3) [N·s/m]
    mass: float  # [kg]
    inertia: FloatArray  # (3, 3) [kg·m²], object frame
    planar: bool = False  # in-plane motion only: (x, y) translation, rotation about z

    @property
    def matrix_gains(self) -> bool:
        """Whether the gains are per-contact 3×3 matrices."""
        return self.kp.ndim == 3


def resolve_inputs(
    plan_or_grasp: Any,
    *,
    forces: Any = None,
    kp: Any = None,
    kv: Any = None,
    mass: Any = None,
    inertia: Any = None,
    planar: Any = None,
) -> SimInputs:
    r"""The grasp, forces and gains from a plan or from explicit arguments.

    Parameters
    ----------
    plan_or_grasp
        A :class:`~handctrl.Grasp` (then ``forces`` and ``kp`` are required), any object with
        ``.grasp`` and ``.forces`` — a :class:`~handctrl.ForcePlan`, or a ``GraspPlan`` whose
        ``.gains`` (``.kp``, ``.kv``, ``.weights``) give the default gains
        :math:`k_{pi} = k_p w_i`, :math:`k_{vi} = k_v w_i` — or a :class:`SimInputs`.
    forces
        The contact forces (n, 3) [N] (or a plan whose ``.forces`` they are).
    kp, kv
        Finger stiffness and damping: scalar, (n,), (3, 3) or (n, 3, 3) [N/m], [N·s/m]; ``kv``
        defaults to 0 without a plan.
    mass, inertia
        The object's mass [kg] and inertia (3, 3) [kg·m²] about O (object frame); default the
        grasp's.
    planar
        In-plane motion only (x, y translation, rotation about z); default the plan's
        (``gains.planar`` of a ``GraspPlan``, ``planar`` of a ``ForcePlan``), else False.

    Returns
    -------
    SimInputs
        Explicit arguments override the plan's.
    """
    gains = None
    if isinstance(plan_or_grasp, SimInputs):
        inp = plan_or_grasp
        if forces is kp is kv is mass is inertia is planar is None:
            return inp
        plan_or_grasp, gains = inp.grasp, None
        planar = inp.planar if planar is None else planar
        forces = inp.forces if forces is None else forces
        kp = inp.kp if kp is None else kp
        kv = inp.kv if kv is None else kv
    if isinstance(plan_or_grasp, Grasp):
        grasp = plan_or_grasp
    elif hasattr(plan_or_grasp, "grasp") and hasattr(plan_or_grasp, "forces"):
        grasp = plan_or_grasp.grasp
        if forces is None:
            forces = plan_or_grasp.forces
        gains = getattr(plan_or_grasp, "gains", None)
        if planar is None:
            planar = _plan_planar(plan_or_grasp, gains)
    else:
        raise GraspError(
            "plan_or_grasp", "a Grasp, ForcePlan or GraspPlan", type(plan_or_grasp).__name__
        )
    if not isinstance(grasp, Grasp):
        raise GraspError(
            "plan_or_grasp", "a plan whose .grasp is a handctrl.Grasp", type(grasp).__name__
        )
    if forces is None:
        raise GraspError("forces", "the planned forces (n, 3) with a bare Grasp", "None")
    if hasattr(forces, "forces") and hasattr(forces, "status"):
        forces = forces.forces
    f = as_vectors("forces", forces)
    same_shape("points", grasp.points, "forces", f)
    if gains is not None:
        kp, kv = _plan_gains(gains, kp, kv)
    if kp is None:
        raise GraspError("kp", "the finger stiffness (scalar, (n,) or (n, 3, 3)) [N/m]", "None")
    kp_a = as_gains("kp", kp, grasp.n)
    kv_a = as_gains("kv", 0.0 if kv is None else kv, grasp.n)
    if kp_a.ndim != kv_a.ndim:  # one scalar, one matrix: both matrices
        kp_a = kp_a if kp_a.ndim == 3 else kp_a[:, None, None] * np.eye(3)
        kv_a = kv_a if kv_a.ndim == 3 else kv_a[:, None, None] * np.eye(3)
    m = grasp.mass if mass is None else mass
    J = grasp.inertia if inertia is None else inertia
    if m is None or J is None:
        raise GraspError(
            "mass",
            "the object's mass [kg] and inertia (3, 3) [kg·m²]",
            "None",
            detail="the simulation needs the object's mass and inertia (Grasp(mass=, "
            "inertia=) or mass=, inertia=)",
        )
    if mass is not None or inertia is not None:
        grasp = grasp.replace(mass=m, inertia=J)  # validated as the grasp's own
    flat = as_bool("planar", False if planar is None else planar)
    if flat:
        check_planar(grasp.points)
    if grasp.mass is None or grasp.inertia is None:  # replace() validated them: unreachable
        raise GraspError("mass", "the object's mass and inertia", "None")
    return SimInputs(grasp, f, kp_a, kv_a, grasp.mass, grasp.inertia, flat)


def _plan_planar(plan: Any, gains: Any) -> bool:
    """Whether a plan is a planar one: its gains' ``planar`` (a ``GraspPlan``) or its own."""
    for source in (gains, getattr(plan, "force_plan", None), plan):
        value = getattr(source, "planar", None)
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
    return False


def _plan_gains(gains: Any, kp: Any, kv: Any) -> tuple[Any, Any]:
    r"""The plan's gains :math:`k_{pi} = k_p w_i`, :math:`k_{vi} = k_v w_i` where not given;
    6×6 fingertip weights (the rolling and soft models') as the translational springs the
    simulation has, with the finger's rotation relaxed (as the point model takes them,
    :func:`~handctrl.gains.models.relaxed_translation`).
    """
    w = np.asarray(gains.weights, dtype=np.float64)
    if w.ndim == 3 and w.shape[-2:] == (6, 6):
        from handctrl.gains.models import relaxed_translation

        w = relaxed_translation(w)
    if kp is None:
        if not np.isfinite(gains.kp):
            raise GraspError(
                "kp",
                "a plan with finite gains, or kp=",
                f"gains.kp = {gains.kp}",
                detail="the plan has no selected gain (no compatible gain, see its message); "
                "pass kp= (and kv=) explicitly",
            )
        kp = float(gains.kp) * w
    if kv is None:
        kv = float(gains.kv) * w if np.isfinite(gains.kv) else 0.0
    return kp, kv
