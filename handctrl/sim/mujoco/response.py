r"""How a held object responds after a reference time: exponential growth, creep or settling.

With friction contacts the response of a grasp below its stabilising gain need not grow
exponentially: MuJoCo's soft Coulomb contacts let the object creep. :func:`classify_response`
therefore fits both models and says which the data support, by a criterion that depends on no
disturbance axis and no drift threshold.

The deviation from the pose at the reference time :math:`t_0` (a kick, a push, the end of the
settle time) is :math:`e(t) = \sqrt{\theta(t)^2 + (|\Delta p(t)|/L)^2}` [rad]: θ the rotation
angle of the object from its orientation at :math:`t_0`, Δp the displacement of its centre, L
the object's size. Over the window :math:`[t_0 + \text{delay}, T]` two models are fitted by least
squares: :math:`\log e = \log e_0 + \sigma t` (exponential, rate σ [1/s]) and
:math:`e = a + c\,t` (creep, rate c [rad/s]). The verdict:

- ``"drops"``: the object left the hand;
- ``"diverges"``: σ > 0, e grew by more than a factor e over the window and the exponential
  model fits at least as well (R²) as the linear one;
- ``"departs"``: not diverging, it stayed in the hand but turned more than 10° (or moved more
  than 5 mm) away from its planned pose at some time of the run, before ``t_0`` included: the
  planned equilibrium was lost (below its stabilising gain a grasp may roll away while it
  settles and rest far from the plan, which the fit after ``t_0`` does not see);
- ``"creeps"``: not diverging, but growing: c > 0 and e at the end > 1.1 × e at the start of
  the window;
- ``"settles"``: otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray, as_scalar
from handctrl.errors import GraspError
from handctrl.theory.spatial import quaternion_to_matrix

__all__ = [
    "DEPART_DRIFT",
    "DEPART_ROTATION",
    "UNSTABLE_VERDICTS",
    "VERDICTS",
    "Response",
    "classify_response",
]

#: The verdicts of :func:`classify_response`, worst first.
VERDICTS = ("drops", "diverges", "departs", "creeps", "settles")
#: The verdicts of an unstable response (:attr:`Response.unstable`).
UNSTABLE_VERDICTS = ("drops", "diverges", "departs")
#: "departs": the largest rotation [rad] and displacement [m] from the planned pose a held
#: object may reach (module doc).
DEPART_ROTATION = float(np.radians(10.0))
DEPART_DRIFT = 5e-3


@dataclass(frozen=True)
class Response:
    """The response after a reference time (module doc)."""

    verdict: str  #: one of :data:`VERDICTS`
    growth_rate: float  #: σ [1/s] of the exponential fit
    creep_rate: float  #: c [rad/s] of the linear fit
    r2_exponential: float  #: R² of the exponential fit (of log e)
    r2_linear: float  #: R² of the linear fit
    growth: float  #: e at the end / e at the start of the window
    start_deviation: float  #: e at the start of the window [rad]
    end_deviation: float  #: e at the end [rad]
    start: float  #: reference time t_0 [s]
    window: tuple[float, float]  #: the fitted window [s]

    @property
    def unstable(self) -> bool:
        """Dropped, departed from the plan or diverging (creep and settling are not)."""
        return self.verdict in UNSTABLE_VERDICTS


def _fit(t: FloatArray, y: FloatArray) -> tuple[float, float]:
    """Slope and R² of the least-squares line y = a + b t."""
    A = np.stack([t, np.ones_like(t)], axis=1)
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    ss = float(np.sum((y - y.mean()) ** 2))
    return float(coef[0]), (1.0 - float(np.sum(res**2)) / ss) if ss > 0 else 1.0


def deviation(
    time: FloatArray, position: FloatArray, quaternion: FloatArray, start: float, length: float
) -> FloatArray:
    """e(t) (T,) [rad] from the pose at ``start`` (module doc); quaternions (x, y, z, w)."""
    k0 = max(int(np.searchsorted(time, start, side="right")) - 1, 0)
    R0 = quaternion_to_matrix(quaternion[k0])
    c = 0.5 * (np.einsum("tab,ab->t", quaternion_to_matrix(quaternion), R0) - 1.0)
    theta = np.arccos(np.clip(c, -1.0, 1.0))
    out: FloatArray = np.sqrt(
        theta**2 + (np.linalg.norm(position - position[k0], axis=1) / length) ** 2
    )
    return out


def classify_response(
    result: Any, start: float, length: float, *, delay: float = 0.5, every: int = 10
) -> Response:
    """The verdict of a MuJoCo run after ``start`` [s] (module doc).

    Parameters
    ----------
    result
        A :class:`~handctrl.sim.mujoco.MujocoResult` (its time, position, quaternion, dropped,
        max_rotation and max_drift from the planned pose).
    start
        The reference time t_0 [s] (a kick, a push, the settle time).
    length
        The object's size L [m] that weighs translation against rotation.
    delay
        The fit starts this long after ``start`` [s] (the kick's transient).
    every
        Fit every k-th tick.
    """
    start = as_scalar("start", start, minimum=0.0)
    length = as_scalar("length", length, minimum=0.0, strict=True)
    delay = as_scalar("delay", delay, minimum=0.0)
    t = result.time
    if not start + delay < t[-1]:
        raise GraspError(
            "start",
            f"a reference time before {t[-1] - delay:g} s (the run end − delay)",
            f"{start:g}",
        )
    e = deviation(t, result.position, result.quaternion, start, length)
    k1 = int(np.searchsorted(t, start + delay))
    tw, y = t[k1::every], e[k1::every]
    if len(tw) < 3:
        tw, y = t[k1:], e[k1:]
    sigma, r2e = _fit(tw, np.log(np.maximum(y, 1e-12)))
    rate, r2l = _fit(tw, y)
    m = max(len(y) // 20, 1)
    e0, e1 = float(y[:m].mean()), float(y[-m:].mean())
    growth = e1 / max(e0, 1e-15)
    if result.dropped:
        verdict = "drops"
    elif sigma > 0 and growth > np.e and r2e >= r2l:
        verdict = "diverges"
    elif result.max_rotation > DEPART_ROTATION or result.max_drift > DEPART_DRIFT:
        verdict = "departs"
    elif rate > 0 and growth > 1.1:
        verdict = "creeps"
    else:
        verdict = "settles"
    return Response(
        verdict, sigma, rate, r2e, r2l, growth, e0, e1, float(start), (float(tw[0]), float(t[-1]))
    )
