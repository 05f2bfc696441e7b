r"""What a hand controller holds the fingers to: the planned fingertip targets and forces, the
fingertip impedance around them and the null-space posture, validated once, frozen.

The fingertip law it parametrises (paper eq. 61 at the fingertips, :mod:`handctrl.control`):

.. math:: F_i = f_{d,i} + K_i (x_{d,i} - x_i) - D_i \dot x_i ,
          \qquad m_{d,i} = a_i \times f_{d,i},
          \qquad y = K_n (q_p - q) - D_n \dot q \ \text{(posture, in the null space)}.

The desired force acts at the point :math:`x_i + a_i` (the planned contact point; the arm
:math:`a_i` is fixed in the palm frame): at the control point it is the wrench
:math:`(f_{d,i}, m_{d,i})`. With the control point at the pad centre and a force with a
tangential part, :math:`m_{d,i} \ne 0`: without it the finger would push at the pad centre, the
pad would have to balance the moment :math:`(x_i - p_i)\times f_{d,i}` of the contact force, and
the object would settle away from the plan by an offset that grows as 1/k_p.

Idle fingers (the joints of a hand on no fingertip's chain, :attr:`Hand.idle_joints
<handctrl.hand.Hand.idle_joints>`, e.g. the ring finger of a thumb–index–middle grasp) carry no
fingertip law and no contact force: the posture term holds them, with their own gains
``idle_kp``, ``idle_kv`` (there :math:`N = I` exactly, since no fingertip Jacobian has a column
on them).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from handctrl._validation import FloatArray, as_gains, as_per_contact, as_vectors, read_only
from handctrl.hand.model import Hand

__all__ = ["IDLE_KP", "IDLE_KV", "ImpedancePlan"]

#: Default joint stiffness of idle fingers [N·m/rad]: 0.1 rad off the posture costs 0.05 N·m, a
#: 16th of the Allegro's 0.7 N·m actuator range.
IDLE_KP = 0.5
#: Default joint damping of idle fingers [N·m·s/rad]: ζ ≈ 0.2–0.9 on the Allegro's joints
#: (inertias 1.7e-5–9e-4 kg·m²) with IDLE_KP, and k_v·dt/I ≤ 0.3 at 1 kHz.
IDLE_KV = 0.005


def _checked(hand: Hand, name: str, value: Any) -> FloatArray:
    """``value`` validated as the field ``name`` of an :class:`ImpedancePlan` for ``hand``."""
    n = hand.n
    if name in ("targets", "forces", "arms"):
        return read_only(as_vectors(name, value, rows=n, per="row per finger"))
    if name in ("kp", "kv"):
        return read_only(as_gains(name, value, n, matrix=True))
    if name in ("null_kp", "null_kv"):
        return read_only(as_per_contact(name, value, n, minimum=0.0))
    if name in ("idle_kp", "idle_kv"):
        return read_only(as_per_contact(name, value, len(hand.idle_joints), minimum=0.0))
    return read_only(hand.check_q(value, name))  # q_posture


@dataclass(frozen=True, eq=False)
class ImpedancePlan:
    r"""The set-point and gains of a hand controller (module docstring), per finger i.

    Build it with :meth:`build` (validated); change it with :meth:`replace` (validates only what
    changes and keeps the other arrays, so a law can tell what changed by identity).

    Attributes
    ----------
    targets
        Desired fingertip (pad centre) positions x_d (n, 3) [m], palm frame.
    forces
        Desired forces f_d (n, 3) [N] each finger applies **on the object**, palm frame.
    kp, kv
        Fingertip stiffness K_i [N/m] and damping D_i [N·s/m], (n, 3, 3) symmetric PSD.
    q_posture
        The null-space posture q_p (nq,) [rad].
    null_kp, null_kv
        Posture stiffness [N·m/rad] and damping [N·m·s/rad] per finger (n,).
    idle_kp, idle_kv
        Joint stiffness [N·m/rad] and damping [N·m·s/rad] of the idle joints, one per
        ``hand.idle_joints`` (empty when every finger is in contact).
    arms
        Where each desired force acts, relative to its target: :math:`a_i` (n, 3) [m], palm
        frame (the planned contact point minus the pad centre; zero: at the control point).
    """

    targets: FloatArray
    forces: FloatArray
    kp: FloatArray
    kv: FloatArray
    q_posture: FloatArray
    null_kp: FloatArray
    null_kv: FloatArray
    idle_kp: FloatArray
    idle_kv: FloatArray
    arms: FloatArray

    # The keywords of HandController, deliberately: the plan is what they describe.
    @classmethod
    def build(
        cls,
        hand: Hand,
        targets: Any,
        forces: Any,
        *,
        kp: Any,
        kv: Any = 0.0,
        q_posture: Any = None,
        null_kp: Any = 0.0,
        null_kv: Any = 0.0,
        idle_kp: Any = IDLE_KP,
        idle_kv: Any = IDLE_KV,
        arms: Any = None,
    ) -> ImpedancePlan:
        """A validated plan for ``hand``: gains as a scalar, (n,), (3, 3) or (n, 3, 3); null
        gains scalar or (n,); idle gains scalar or one per idle joint; ``q_posture`` default
        ``hand.q_default``; ``arms`` default zero (the forces act at the control points).
        """
        posture = hand.q_default if q_posture is None else q_posture
        values = {
            "targets": targets,
            "forces": forces,
            "kp": kp,
            "kv": kv,
            "q_posture": posture,
            "null_kp": null_kp,
            "null_kv": null_kv,
            "idle_kp": idle_kp,
            "idle_kv": idle_kv,
            "arms": np.zeros((hand.n, 3)) if arms is None else arms,
        }
        return cls(**{name: _checked(hand, name, v) for name, v in values.items()})

    def replace(self, hand: Hand, **changes: Any) -> ImpedancePlan:
        """A copy with the given fields changed (None: unchanged), validated like :meth:`build`."""
        given = {name: v for name, v in changes.items() if v is not None}
        return replace(self, **{name: _checked(hand, name, v) for name, v in given.items()})

    @property
    def has_posture(self) -> bool:
        """Whether a posture term acts (some null-space or idle gain is positive)."""
        gains = (self.null_kp, self.null_kv, self.idle_kp, self.idle_kv)
        return bool(any(np.any(g > 0.0) for g in gains))

    @property
    def moments(self) -> FloatArray:
        r"""The desired moments about the control points, :math:`m_{d,i} = a_i \times f_{d,i}`
        (n, 3) [N·m], palm frame: the desired force acting at :math:`x_i + a_i`.
        """
        out: FloatArray = np.cross(self.arms, self.forces)
        return out

    @property
    def has_moments(self) -> bool:
        """Whether some desired force acts off its control point (an arm is not zero)."""
        return bool(np.any(self.arms != 0.0))

    def moment_columns(self, hand: Hand) -> FloatArray:
        r"""M (3, nv): column k the desired moment of the finger joint k moves (the sum over the
        fingers sharing it; zero on idle joints), so that
        :math:`\sum_i J_{\omega,i}^T m_{d,i} = \sum_a M_{ak} J_{\omega,ak}` with
        :math:`J_\omega` the angular rows of the world joint Jacobian.
        """
        out = np.zeros((3, hand.nv))
        if self.has_moments:
            m = self.moments
            for i, cols in enumerate(hand.finger_joints):
                out[:, cols] += m[i][:, None]
        return out

    def fingertip_bias(self) -> FloatArray:
        """The constant part of the fingertip law, :math:`K_i x_{d,i} + f_{d,i}` stacked (3n,)."""
        return (np.einsum("nab,nb->na", self.kp, self.targets) + self.forces).ravel()

    def joint_null_gains(self, hand: Hand) -> tuple[FloatArray, FloatArray]:
        """The posture gains per joint (nv,), (nv,): each finger's on its own joints, the idle
        gains on the idle joints, the largest null gain on joints shared by fingers (a wrist).
        """
        kn = np.full(hand.nv, self.null_kp.max(initial=0.0))
        dn = np.full(hand.nv, self.null_kv.max(initial=0.0))
        for i, cols in enumerate(hand.finger_joints):
            kn[cols], dn[cols] = self.null_kp[i], self.null_kv[i]
        idle = list(hand.idle_joints)
        kn[idle], dn[idle] = self.idle_kp, self.idle_kv
        return kn, dn
