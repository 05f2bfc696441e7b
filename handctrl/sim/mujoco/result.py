r"""What a MuJoCo run measured (:func:`handctrl.sim.mujoco.run_mujoco`): frozen, JSON-ready.

A :class:`Push` (a short external force on the object) is what a run may be asked to withstand;
its :class:`PushOutcome` and the whole :class:`MujocoResult` are measured from the
:class:`Recording` of the loop (:mod:`.loop`), tick by tick.

Definitions (positions of the object's centre in the palm frame, p_0 where it was put: its
placement, plus the scene's ``object_offset``):

- drift d(t) = |p(t) − p_0|; ``max_drift`` = max d, ``final_drift`` = d(T);
- ``drift_after`` = max over t ≥ ``settle_time`` of |p(t) − p(settle_time)| (the creep once the
  contacts have settled);
- ``rotation`` = angle of the object's rotation from its placement [rad];
- cone use of finger i = |f_t| / (μ_i f_n) of its force on the object (with ``contact="sticky"``
  the constraint never slides and a value above 1 means the force has left the cone, the
  theory's slip). It is reported, not used to detect slip: MuJoCo's soft friction slides at cone
  use 0.990–0.998;
- **slide** of finger i: the relative sliding of the pad's material point on the object's surface,
  :math:`s_i(t) = |\int_{t_0}^{t} v_{s,i}\,dt|` with :math:`v_{s,i}` the tangential velocity of
  the pad relative to the object at the contact, in the object frame (rolling does not slide),
  from the end of the start-up :data:`STARTUP` (the contacts start unloaded: MuJoCo's soft
  contacts build their force from a small penetration); ``first_slip`` is the first time it
  exceeds :data:`SLIDE_THRESHOLD` (0.05 mm); ``max_slide`` its largest value;
  ``slip_distance`` the path length :math:`\int |v_{s,i}|\,dt`;
- ``dropped``: the object went farther than ``drop_distance`` from p_0, first at ``drop_time``;
  ``held`` = not dropped; ``slipped`` = some contact slid or the object fell (a fall is never
  "no slip"); ``first_loss`` (n,): the first time after the start-up a pad lost its contact;
- saturation: ticks at which the controller clipped a torque to its limit.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from handctrl._validation import FloatArray, as_scalar, as_vector3, read_only
from handctrl.sim.mujoco.response import Response, classify_response

if TYPE_CHECKING:
    from handctrl.sim.mujoco.scene import MujocoScene

__all__ = [
    "SLIDE_THRESHOLD",
    "SLIP_RATIO",
    "STARTUP",
    "MujocoResult",
    "Push",
    "PushOutcome",
    "Recording",
    "slide",
]

#: Cone use at MuJoCo's elliptic cone, to rounding (reported; slip is detected by the slide).
SLIP_RATIO = 0.999
#: The relative slide of a pad on the object [m] beyond which the contact has slipped.
SLIDE_THRESHOLD = 5e-5
#: Start-up time [s] during which the contacts load and slip is not counted.
STARTUP = 0.02


def _num(x: Any) -> Any:
    """JSON-ready numbers: arrays to lists, inf/nan to None."""
    if isinstance(x, np.ndarray):
        return [_num(v) for v in x.tolist()] if x.ndim else _num(float(x))
    if isinstance(x, list):
        return [_num(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if np.isfinite(x) else None
    if isinstance(x, (np.integer, np.bool_)):
        return x.item()
    return x


def _fmt(x: Any, unit: str = "", scale: float = 1.0) -> str:
    arr = np.atleast_1d(np.asarray(x, dtype=float)) * scale
    text = ", ".join(f"{v:.3g}" for v in arr)
    return (f"[{text}]" if arr.size > 1 else text) + unit


@dataclass(frozen=True, eq=False)
class Push:
    """An external force (and torque) on the object's centre, palm frame, for a short time.

    A value: equal (and hashed alike) when force, start, duration and torque are equal.
    """

    force: Any = field(default_factory=lambda: np.zeros(3))  # (3,) [N], stored read-only
    start: float = 0.5  # [s]
    duration: float = 0.005  # [s]
    torque: Any = field(default_factory=lambda: np.zeros(3))  # (3,) [N·m], stored read-only

    def __post_init__(self) -> None:
        object.__setattr__(self, "force", read_only(as_vector3("push.force", self.force)))
        object.__setattr__(self, "torque", read_only(as_vector3("push.torque", self.torque)))
        object.__setattr__(self, "start", as_scalar("push.start", self.start, minimum=0.0))
        object.__setattr__(
            self, "duration", as_scalar("push.duration", self.duration, minimum=0.0, strict=True)
        )

    def _key(self) -> tuple[Any, ...]:
        return (tuple(self.force.tolist()), self.start, self.duration, tuple(self.torque.tolist()))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Push):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    @property
    def impulse(self) -> float:
        """|force| · duration [N·s]."""
        return float(np.linalg.norm(self.force) * self.duration)

    @property
    def wrench(self) -> FloatArray:
        """[force, torque] (6,) [N, N·m], palm frame (MuJoCo's ``xfrc_applied`` of the object)."""
        return np.concatenate([self.force, self.torque])

    def ticks(self, dt: float) -> tuple[int, int]:
        """The first tick the push acts and the first it no longer does, at period dt [s]."""
        k0 = round(self.start / dt)
        return k0, k0 + max(round(self.duration / dt), 1)


@dataclass(frozen=True, eq=False)
class Recording:
    """What the loop recorded at every tick (T ticks), before any measurement."""

    dt: float  # [s] the control period = MuJoCo's step
    position: FloatArray  # (T, 3) [m] the object's centre, palm frame
    quaternion: FloatArray  # (T, 4) the object's orientation (x, y, z, w), palm frame
    quaternion0: FloatArray  # (4,) at the placement (x, y, z, w)
    force: FloatArray  # (T, n, 3) [N] each finger on the object, palm frame
    cone_ratio: FloatArray  # (T, n) |f_t| / (μ f_n)
    slip_speed: FloatArray  # (T, n) [m/s]
    torque_ratio: FloatArray  # (T,) max_k |τ_k| / τ_max,k
    wall_time: float  # [s] of the loop
    controller_time: float  # [s] spent in HandController.step
    slip_velocity: FloatArray | None = None  # (T, n, 3) [m/s] pad relative to object, object frame
    contact_point: FloatArray | None = None  # (T, n, 3) [m] on the object, object frame (nan: none)
    in_contact: np.ndarray | None = None  # (T, n) bool
    contact_overflow: int = 0  # ticks with more pad contacts than the monitor's slots


@dataclass(frozen=True, eq=False)
class PushOutcome:
    """The object's response to a :class:`Push` (module definitions)."""

    impulse: float  # [N·s]
    start: float  # [s] when it started
    peak_displacement: float  # [m] largest |p − p_pre| after the push starts
    residual: float  # [m] |p − p_pre| averaged over the last 50 ms
    recovery_time: float  # [s] after the push ends, until |p − p_pre| stays within 10 % of peak
    max_cone_ratio: FloatArray  # (n,) during and after the push
    slipped: bool  # a contact slid by more than SLIDE_THRESHOLD after the push started
    slip_distance: FloatArray  # (n,) [m] path length of the sliding after the push started
    first_slip: float  # [s] first time a slide since the push exceeded SLIDE_THRESHOLD (nan: none)
    slide: FloatArray  # (n,) [m] net slide over the 0.5 s after the push started
    response: Response | None = None  # growth / creep after the push (None: too short a run)


@dataclass(frozen=True, eq=False)
class MujocoResult:
    """Trajectories (T ticks) and the measured outcome of one run (module definitions)."""

    time: FloatArray  # (T,) [s]
    position: FloatArray  # (T, 3) [m] palm frame
    rotation: FloatArray  # (T,) [rad]
    force: FloatArray  # (T, n, 3) [N] each finger on the object, palm frame
    cone_ratio: FloatArray  # (T, n)
    slip_speed: FloatArray  # (T, n) [m/s]
    torque_ratio: FloatArray  # (T,) max_k |τ_k| / τ_max,k
    max_drift: float  # [m]
    drift_after: float  # [m]
    final_drift: float  # [m]
    max_rotation: float  # [rad]
    dropped: bool
    saturation_count: int
    saturation_fraction: float
    fault_count: int
    max_cone_ratio: FloatArray  # (n,) after the start-up
    first_slip: FloatArray  # (n,) [s] slide > SLIDE_THRESHOLD first, nan where none
    slip_distance: FloatArray  # (n,) [m] path length of the sliding
    push: PushOutcome | None
    sim_time: float  # [s]
    wall_time: float  # [s]
    controller_time: float  # [s] spent in HandController.step
    settle_time: float
    kp: Any
    kv: Any
    palm: Any
    gravity: FloatArray  # (3,) palm frame
    contact: str
    control_point: str
    fingers: tuple[str, ...]
    object_name: str
    slip_velocity: FloatArray  # (T, n, 3) [m/s] pad relative to the object, object frame
    max_slide: FloatArray  # (n,) [m] after the start-up
    drop_time: float  # [s] first time the drift exceeded drop_distance (nan: none)
    first_loss: FloatArray  # (n,) [s] first loss of contact after the start-up (nan: none)
    in_contact: np.ndarray  # (T, n) bool
    quaternion: FloatArray  # (T, 4) the object's orientation (x, y, z, w), palm frame
    object_size: float  # [m] L of the response's deviation (radius, half edge)
    hold: Response | None  # the response after settle_time (None: too short a run)

    @property
    def push_start(self) -> float:
        """When the push started [s] (nan: none)."""
        return float("nan") if self.push is None else self.push.start

    def response(self, start: float, length: float | None = None) -> Response:
        """:func:`~handctrl.sim.mujoco.classify_response` after ``start`` [s] (L: the object's
        size unless given).
        """
        return classify_response(self, start, self.object_size if length is None else length)

    def slide(self, start: float, end: float) -> FloatArray:
        """The net slide of each pad on the object between two times [s] (n,) [m]."""
        return slide(self.slip_velocity, self.time[1] - self.time[0], start, end)

    @property
    def real_time_factor(self) -> float:
        """Simulated time / wall time of the loop (controller, engine and recording)."""
        return self.sim_time / max(self.wall_time, 1e-300)

    @property
    def first_saturation(self) -> float:
        """Time [s] of the first tick whose torque reached a limit (nan: none)."""
        hit = np.flatnonzero(self.torque_ratio >= 1.0 - 1e-12)
        return float(self.time[hit[0]]) if hit.size else float("nan")

    @property
    def held(self) -> bool:
        """The object stayed in the hand (not dropped)."""
        return not self.dropped

    @property
    def slipped(self) -> bool:
        """Some contact slid (after the start-up), or the object fell."""
        return bool(np.any(np.isfinite(self.first_slip))) or self.dropped

    @classmethod
    def from_recording(
        cls,
        rec: Recording,
        scene: MujocoScene,
        *,
        push: Push | None,
        settle_time: float,
        drop_distance: float,
        saturation_count: int,
        fault_count: int,
        kp: Any,
        kv: Any,
        palm: Any,
        control_point: str,
    ) -> MujocoResult:
        """Measure a run (module definitions) from what its loop recorded.

        Parameters
        ----------
        rec, scene
            The loop's recording and the scene it ran in.
        push
            The push the run applied, if any.
        settle_time, drop_distance
            Start [s] of the window of ``drift_after``; the drift [m] beyond which the object
            counts as dropped.
        saturation_count, fault_count
            The controller's counters at the end of the run.
        kp, kv, palm, control_point
            What the run used (reported as they are).
        """
        dt, position, cone_ratio = rec.dt, rec.position, rec.cone_ratio
        ticks, n = cone_ratio.shape
        t = dt * np.arange(1, ticks + 1, dtype=np.float64)
        T = scene.placement.transform_object_to_palm
        d = np.linalg.norm(position - (T[:3, 3] + scene.object_offset), axis=1)
        k_settle = min(round(settle_time / dt), ticks - 1)
        after = np.linalg.norm(position[k_settle:] - position[k_settle], axis=1)
        rot = 2.0 * np.arccos(np.clip(np.abs(rec.quaternion @ rec.quaternion0), 0.0, 1.0))
        v = np.zeros((ticks, n, 3)) if rec.slip_velocity is None else rec.slip_velocity
        touching = np.ones((ticks, n), bool) if rec.in_contact is None else rec.in_contact
        k0 = int(np.searchsorted(t, STARTUP, side="right"))  # the first tick after the start-up
        s = _slide_curve(v, dt, k0)
        first = _first_time(t, s > SLIDE_THRESHOLD)
        lost = ~touching
        lost[:k0] = False
        far = d > drop_distance
        outcome = None if push is None else _push_outcome(push, t, rec, v)
        size = object_size(scene.shape)
        out = cls(
            time=t,
            position=position,
            rotation=rot,
            force=rec.force,
            cone_ratio=cone_ratio,
            slip_speed=rec.slip_speed,
            torque_ratio=rec.torque_ratio,
            max_drift=float(d.max()),
            drift_after=float(after.max()),
            final_drift=float(d[-1]),
            max_rotation=float(rot.max()),
            dropped=bool(far.any()),
            saturation_count=int(saturation_count),
            saturation_fraction=saturation_count / max(ticks, 1),
            fault_count=int(fault_count),
            max_cone_ratio=cone_ratio[t > STARTUP].max(axis=0),
            first_slip=first,
            slip_distance=rec.slip_speed.sum(axis=0) * dt,
            push=outcome,
            sim_time=ticks * dt,
            wall_time=rec.wall_time,
            controller_time=rec.controller_time,
            settle_time=settle_time,
            kp=kp,
            kv=kv,
            palm=palm,
            gravity=scene.gravity,
            contact=scene.contact,
            control_point=control_point,
            fingers=scene.hand.fingers,
            object_name=type(scene.shape).__name__,
            slip_velocity=v,
            max_slide=s.max(axis=0) if ticks else np.zeros(n),
            drop_time=float(t[np.argmax(far)]) if far.any() else float("nan"),
            first_loss=_first_time(t, lost),
            in_contact=touching,
            quaternion=rec.quaternion,
            object_size=size,
            hold=None,
        )
        return dataclasses.replace(
            out,
            hold=_maybe_response(out, settle_time),
            push=None
            if out.push is None
            else dataclasses.replace(out.push, response=_maybe_response(out, out.push_start)),
        )

    def summary(self) -> dict[str, Any]:
        """A JSON-ready dictionary of the scalar outcome (no trajectories)."""
        out: dict[str, Any] = {
            "object": self.object_name,
            "palm": self.palm,
            "gravity": self.gravity,
            "contact": self.contact,
            "control_point": self.control_point,
            "kp": self.kp,
            "kv": self.kv,
            "sim_time_s": self.sim_time,
            "wall_time_s": self.wall_time,
            "real_time_factor": self.real_time_factor,
            "max_drift_m": self.max_drift,
            "drift_after_m": self.drift_after,
            "settle_time_s": self.settle_time,
            "final_drift_m": self.final_drift,
            "max_rotation_rad": self.max_rotation,
            "dropped": self.dropped,
            "held": self.held,
            "slipped": self.slipped,
            "saturation_count": self.saturation_count,
            "saturation_fraction": self.saturation_fraction,
            "first_saturation_s": self.first_saturation,
            "fault_count": self.fault_count,
            "max_torque_ratio": float(self.torque_ratio.max()),
            "fingers": list(self.fingers),
            "max_cone_ratio": self.max_cone_ratio,
            "first_slip_s": self.first_slip,
            "slip_distance_m": self.slip_distance,
            "max_slide_m": self.max_slide,
            "slide_threshold_m": SLIDE_THRESHOLD,
            "drop_time_s": self.drop_time,
            "first_contact_loss_s": self.first_loss,
        }
        responses: tuple[tuple[str, Response | None], ...] = (
            ("hold", self.hold),
            ("push_response", None if self.push is None else self.push.response),
        )
        for name, resp in responses:
            if resp is not None:
                out[name] = {
                    "verdict": resp.verdict,
                    "from_s": resp.start,
                    "growth_rate_per_s": resp.growth_rate,
                    "creep_rate_rad_per_s": resp.creep_rate,
                    "growth": resp.growth,
                }
        if self.push is not None:
            p = self.push
            out["push"] = {
                "impulse_Ns": p.impulse,
                "peak_displacement_m": p.peak_displacement,
                "residual_m": p.residual,
                "recovery_time_s": p.recovery_time,
                "max_cone_ratio": p.max_cone_ratio,
                "slipped": p.slipped,
                "slip_distance_m": p.slip_distance,
                "first_slip_s": p.first_slip,
                "slide_0_5s_m": p.slide,
            }
        nested = ("push", "hold", "push_response")
        return {k: _num(v) for k, v in out.items()} | {
            k: {a: _num(b) for a, b in out[k].items()} for k in nested if k in out
        }

    def __str__(self) -> str:
        verdict = f"DROPPED at t = {self.drop_time:.3g} s" if self.dropped else "held"
        if np.any(np.isfinite(self.first_slip)):
            verdict += (
                f"; a contact slid (> {SLIDE_THRESHOLD * 1e3:g} mm) first at "
                f"t = {np.nanmin(self.first_slip):.3g} s"
            )
        palm = repr(self.palm) if isinstance(self.palm, str) else "as given"
        lines = [
            f"MuJoCo: {self.object_name} held by {', '.join(self.fingers)}; palm {palm} "
            f"(gravity {_fmt(self.gravity, ' m/s²')} in the palm frame), {self.contact} "
            f"contacts, control at the {self.control_point}; k_p = {_fmt(self.kp, ' N/m')}, "
            f"k_v = {_fmt(self.kv, ' N·s/m')}",
            f"  {self.sim_time:.3g} s simulated in {self.wall_time:.3g} s "
            f"({self.real_time_factor:.1f}× real time)",
            f"  drift: max {self.max_drift * 1e3:.3f} mm, after {self.settle_time:g} s "
            f"{self.drift_after * 1e3:.3f} mm, final {self.final_drift * 1e3:.3f} mm; rotation "
            f"max {np.degrees(self.max_rotation):.3f}°: {verdict}",
            f"  torques: max {100 * self.torque_ratio.max():.0f} % of the limit, saturated "
            f"{self.saturation_count} ticks ({100 * self.saturation_fraction:.1f} %), faults "
            f"{self.fault_count}",
            f"  friction cone use max {_fmt(self.max_cone_ratio)}; slide on the object max "
            f"{_fmt(self.max_slide, ' mm', 1e3)} (path {_fmt(self.slip_distance, ' mm', 1e3)})",
        ]
        if self.hold is not None:
            h = self.hold
            lines.append(
                f"  after {h.start:g} s: {h.verdict} (growth rate {h.growth_rate:.3g} 1/s, creep "
                f"{np.degrees(h.creep_rate):.3g}°/s, ×{h.growth:.3g} over the run)"
            )
        if self.push is not None:
            p = self.push
            lines.append(
                f"  push {p.impulse:.3g} N·s: peak {p.peak_displacement * 1e3:.3f} mm, back to "
                f"{p.residual * 1e3:.3f} mm (recovered in {p.recovery_time:.3g} s); cone use "
                f"{_fmt(p.max_cone_ratio)}; slipped: {'yes' if p.slipped else 'no'}"
            )
        return "\n".join(lines)


def object_size(shape: Any) -> float:
    """L [m] of an object: a sphere's radius, a cylinder's radius, a box's half edge (the largest
    half extent), else the largest distance of its surface from O along the axes.
    """
    for name in ("radius", "a"):
        if hasattr(shape, name):
            return float(getattr(shape, name))
    half = getattr(shape, "half", None)
    if half is not None:
        return float(np.max(half))
    return float(max(np.linalg.norm(shape.surface_point(np.eye(3))[0], axis=1)))


def _maybe_response(r: MujocoResult, start: float) -> Response | None:
    """The response after ``start``, or None when the run ends too soon after it (< 1 s)."""
    if not np.isfinite(start) or r.time[-1] < start + 1.0:
        return None
    return classify_response(r, start, r.object_size)


def _slide_curve(v: FloatArray, dt: float, k0: int) -> FloatArray:
    """|∫ v dt| from tick k0 on (T, n) [m] (0 before k0), v (T, n, 3) [m/s]."""
    s = np.cumsum(v * dt, axis=0)
    base = s[k0 - 1] if k0 > 0 else np.zeros(s.shape[1:])
    out: FloatArray = np.linalg.norm(s - base, axis=2)
    out[:k0] = 0.0
    return out


def _first_time(t: FloatArray, hit: np.ndarray) -> FloatArray:
    """The first time (n,) [s] each column of hit (T, n) is True (nan: never)."""
    if hit.shape[0] == 0:
        return np.full(hit.shape[1], np.nan)
    return np.where(hit.any(axis=0), t[np.argmax(hit, axis=0)], np.nan)


def slide(velocity: FloatArray, dt: float, start: float, end: float) -> FloatArray:
    r"""The net slide :math:`|\int_{start}^{end} v_s\,dt|` of each pad (n,) [m] from the sliding
    velocities (T, n, 3) [m/s] of ticks at t = dt, 2 dt, … (:class:`MujocoResult`).
    """
    k0 = max(round(start / dt), 0)
    k1 = min(round(end / dt), len(velocity))
    out: FloatArray = np.linalg.norm(velocity[k0:k1].sum(axis=0) * dt, axis=1)
    return out


def _push_outcome(push: Push, t: FloatArray, rec: Recording, v: FloatArray) -> PushOutcome:
    """The response to the push: displacement from where the object was just before it; the
    slide counted from the push on.
    """
    dt, position, cone_ratio = rec.dt, rec.position, rec.cone_ratio
    k0, k1 = push.ticks(dt)
    k0, k1 = min(k0, len(t) - 1), min(k1, len(t) - 1)
    pre = position[max(k0 - round(0.05 / dt), 0) : k0 + 1].mean(axis=0)
    d = np.linalg.norm(position - pre, axis=1)
    peak = float(d[k0:].max())
    tail = max(round(0.05 / dt), 1)
    residual = float(np.linalg.norm(position[-tail:].mean(axis=0) - pre))
    outside = np.flatnonzero(d[k1:] > max(0.1 * peak, 1e-9))
    recovery = (
        float("nan")
        if outside.size and outside[-1] == len(d) - k1 - 1
        else (0.0 if not outside.size else float((outside[-1] + 1) * dt))
    )
    s = _slide_curve(v, dt, k0)
    after = (s > SLIDE_THRESHOLD).any(axis=1)
    return PushOutcome(
        impulse=push.impulse,
        start=push.start,
        peak_displacement=peak,
        residual=residual,
        recovery_time=recovery,
        max_cone_ratio=cone_ratio[k0:].max(axis=0),
        slipped=bool(after.any()),
        slip_distance=rec.slip_speed[k0:].sum(axis=0) * dt,
        first_slip=float(t[int(np.argmax(after))]) if after.any() else float("nan"),
        slide=slide(v, dt, k0 * dt, k0 * dt + 0.5),
    )
