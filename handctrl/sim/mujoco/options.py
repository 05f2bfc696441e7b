r"""How a MuJoCo run is set up, in one place: :class:`MujocoOptions`, taken by
:func:`~handctrl.sim.mujoco.run_mujoco` and built from a scenario by
:func:`handctrl.scenario.mujoco.run_scenario`.

Keyword arguments of :func:`~handctrl.sim.mujoco.run_mujoco` are a thin layer over it:
``run_mujoco(hand, placement, plan, shape=ball, duration=1.0)`` is
``run_mujoco(hand, placement, plan, shape=ball, options=MujocoOptions(duration=1.0))``, and
``options`` with keywords is ``options.replace(**keywords)``. Every field is validated on
construction; the per-contact and per-joint fields (gains, ``mu``, ``torque_limits``) are checked
against the hand when the run starts.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from handctrl._validation import (
    FloatArray,
    as_bool,
    as_choice,
    as_int,
    as_real_array,
    as_scalar,
    as_vector3,
    describe,
    known_options,
    read_only,
)
from handctrl.errors import GraspError
from handctrl.sim.mujoco.result import STARTUP, Push
from handctrl.sim.mujoco.scene import COLLIDE, CONTACT_MODELS, palm_gravity

__all__ = ["CONTROL_POINTS", "MAX_TICKS", "MODES", "MujocoOptions"]

#: The most MuJoCo steps one run may take (duration / timestep); beyond: GraspError.
MAX_TICKS = 2_000_000

#: Where the fingertip springs act: the pad centres, or the planned contact points.
CONTROL_POINTS = ("pad", "contact")
#: The controller's laws (:class:`~handctrl.HandController`).
MODES = ("cartesian", "joint")


@dataclass(frozen=True, eq=False)
class MujocoOptions:
    r"""How to run the hand controller holding the object in MuJoCo (validated on construction).

    Options are values: equal (and hashed alike) when every field is equal.

    Attributes
    ----------
    duration
        Simulated time [s]: longer than ``settle_time`` (the run measures the creep after it)
        and than the contacts' start-up :data:`~handctrl.sim.mujoco.STARTUP`, and at most
        :data:`MAX_TICKS` steps.
    timestep
        MuJoCo's step [s], also the control period (> 0).
    palm
        A name of :data:`~handctrl.sim.mujoco.PALM_ORIENTATIONS` or gravity (3,) in the palm
        frame [m/s²].
    push
        An optional :class:`~handctrl.sim.mujoco.Push` on the object.
    kp, kv
        Fingertip gains [N/m], [N·s/m] (scalar, (n,) or (n, 3, 3)); None: the plan's.
    null_kp, null_kv
        Null-space posture gains [N·m/rad], [N·m·s/rad].
    control_point
        ``"pad"`` (the pad centres) or ``"contact"`` (:func:`~handctrl.hand.contact_point_hand`).
    mode
        The controller's ``"cartesian"`` or ``"joint"`` law.
    contact
        ``"friction"`` (MuJoCo's soft Coulomb contacts) or ``"sticky"`` (connect constraints).
    collide
        ``"pads"`` (only the fingertip pads touch the object) or ``"all"``.
    mu
        Friction of each pad (scalar or (n,)); None: the grasp's μ.
    settle_time
        Start [s] of the window of ``drift_after`` (>= 0).
    drop_distance
        The object counts as dropped when it ends farther than this from its placement [m] (> 0).
    torque_limits
        Motor limits [N·m] (scalar or (nv,)); None: the hand's.
    urdf
        The hand's URDF file; None: its registry entry's.
    solref, impratio, noslip_iterations, joint_damping, armature, torsional_friction
        Engine settings of :func:`~handctrl.sim.mujoco.build_scene`: [s], –, –, [N·m·s/rad],
        [kg·m²], [m] (γ: a pad resists spinning on the object up to γ f_n; 0: free spin).
    urdf_joint_dynamics
        Keep the URDF's own joint damping and friction (instead of ``joint_damping``,
        ``armature`` and no friction).
    pinned
        The object is fixed at its placement (the setting of the static upper bound).
    object_mass, object_offset
        The scene's object mass [kg] (None: the shape's; the plan and the controller keep the
        planned weight) and its placement error (3,) [m], palm frame: model mismatches.
    sensor_noise, latency, seed
        White noise [rad] (standard deviation) on the measured joint angles, the delay [s]
        between measurement and torque (a whole number of steps), the noise's seed.
    target_step, step_time
        A displacement (3,) or (n, 3) [m] (palm frame) of the fingertip targets at
        ``step_time`` [s] (None: no step).
    """

    duration: float = 3.0
    timestep: float = 1e-3
    palm: str | FloatArray = "up"
    push: Push | None = None
    kp: float | FloatArray | None = None
    kv: float | FloatArray | None = None
    null_kp: float | FloatArray = 0.5
    null_kv: float | FloatArray = 0.01
    control_point: str = "pad"
    mode: str = "cartesian"
    contact: str = "friction"
    collide: str = "pads"
    mu: float | FloatArray | None = None
    settle_time: float = 0.5
    drop_distance: float = 0.02
    torque_limits: float | FloatArray | None = None
    urdf: str | Path | None = None
    solref: float = 0.005
    impratio: float = 10.0
    noslip_iterations: int = 20
    joint_damping: float = 0.02
    armature: float = 1e-4
    torsional_friction: float = 0.005
    urdf_joint_dynamics: bool = False
    pinned: bool = False
    object_mass: float | None = None
    object_offset: FloatArray | None = None
    sensor_noise: float = 0.0
    latency: float = 0.0
    seed: int = 0
    target_step: FloatArray | None = None
    step_time: float = 0.5

    def __post_init__(self) -> None:
        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        put("duration", as_scalar("duration", self.duration, minimum=0.0, strict=True))
        put("timestep", as_scalar("timestep", self.timestep, minimum=0.0, strict=True))
        put("solref", as_scalar("solref", self.solref, minimum=0.0, strict=True))
        put("impratio", as_scalar("impratio", self.impratio, minimum=0.0, strict=True))
        put("settle_time", as_scalar("settle_time", self.settle_time, minimum=0.0))
        put("drop_distance", as_scalar("drop_distance", self.drop_distance, minimum=0.0))
        put("joint_damping", as_scalar("joint_damping", self.joint_damping, minimum=0.0))
        put("armature", as_scalar("armature", self.armature, minimum=0.0))
        put(
            "torsional_friction",
            as_scalar("torsional_friction", self.torsional_friction, minimum=0.0),
        )
        put("noslip_iterations", as_int("noslip_iterations", self.noslip_iterations, minimum=0))
        put("urdf_joint_dynamics", as_bool("urdf_joint_dynamics", self.urdf_joint_dynamics))
        put("pinned", as_bool("pinned", self.pinned))
        put("sensor_noise", as_scalar("sensor_noise", self.sensor_noise, minimum=0.0))
        put("latency", as_scalar("latency", self.latency, minimum=0.0))
        put("seed", as_int("seed", self.seed, minimum=0))
        put("step_time", as_scalar("step_time", self.step_time, minimum=0.0))
        if self.object_mass is not None:
            put("object_mass", as_scalar("object_mass", self.object_mass, minimum=0.0, strict=True))
        if self.object_offset is not None:
            put("object_offset", read_only(as_vector3("object_offset", self.object_offset)))
        if self.target_step is not None:
            step = as_real_array("target_step", self.target_step)
            if step.shape != (3,) and (step.ndim != 2 or step.shape[1] != 3):
                raise GraspError("target_step", "a (3,) or (n, 3) displacement [m]", describe(step))
            if not np.all(np.isfinite(step)):
                raise GraspError("target_step", "finite values", describe(step))
            put("target_step", read_only(np.array(step, dtype=np.float64)))
        put("control_point", as_choice("control_point", self.control_point, CONTROL_POINTS))
        put("mode", as_choice("mode", self.mode, MODES))
        put("contact", as_choice("contact", self.contact, CONTACT_MODELS))
        put("collide", as_choice("collide", self.collide, COLLIDE))
        palm_gravity(self.palm)  # a known name or a 3-vector
        if not isinstance(self.palm, str):
            put("palm", read_only(self.palm))
        if self.push is not None and not isinstance(self.push, Push):
            raise GraspError("push", "a handctrl.Push or None", type(self.push).__name__)
        for name in ("kp", "kv", "null_kp", "null_kv", "mu", "torque_limits"):
            value = getattr(self, name)
            if value is not None:
                put(name, _numbers(name, value, inf=name == "torque_limits"))
        if self.urdf is not None and not isinstance(self.urdf, (str, Path)):
            raise GraspError("urdf", "a path to a URDF file or None", type(self.urdf).__name__)
        self._check_duration()

    def _check_duration(self) -> None:
        """The run must outlast the settle time and the start-up, within :data:`MAX_TICKS`."""
        least = max(self.settle_time, STARTUP)
        if not self.duration > least:
            which = "settle_time" if self.settle_time >= STARTUP else "start-up"
            raise GraspError(
                "duration",
                f"more than the {which} {least:g} s",
                f"{self.duration:g} s",
                detail=f"expected a duration longer than the {which} {least:g} s (the run "
                f"measures the creep after settle_time = {self.settle_time:g} s; the contacts "
                f"load during the first {STARTUP:g} s), got {self.duration:g} s: lower "
                "settle_time for a shorter run",
            )
        lag = self.latency / self.timestep
        if abs(lag - round(lag)) > 1e-6:
            raise GraspError(
                "latency", f"a whole number of steps of {self.timestep:g} s", f"{self.latency:g} s"
            )
        ticks = self.duration / self.timestep
        if not ticks <= MAX_TICKS:
            raise GraspError(
                "timestep",
                f"at most {MAX_TICKS:,} steps (duration / timestep)",
                f"{self.duration:g} s / {self.timestep:g} s = {ticks:.3g} steps",
            )

    def _key(self) -> tuple[Any, ...]:
        return tuple(
            (v.shape, tuple(v.ravel().tolist())) if isinstance(v, np.ndarray) else v
            for v in (getattr(self, name) for name in FIELDS)
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, MujocoOptions):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def replace(self, **changes: Any) -> MujocoOptions:
        """A copy with some fields changed (validated again); an unknown name is a GraspError
        listing the fields.
        """
        return dataclasses.replace(self, **_known(changes))

    @classmethod
    def resolve(cls, options: MujocoOptions | None, overrides: dict[str, Any]) -> MujocoOptions:
        """``options`` (default ``MujocoOptions()``) with keyword ``overrides`` applied."""
        if options is None:
            return cls(**_known(overrides))
        if not isinstance(options, MujocoOptions):
            raise GraspError(
                "options", "a handctrl.sim.mujoco.MujocoOptions", type(options).__name__
            )
        return options.replace(**overrides) if overrides else options


FIELDS = tuple(f.name for f in dataclasses.fields(MujocoOptions))


def _known(changes: dict[str, Any]) -> dict[str, Any]:
    return known_options(changes, FIELDS, "a MuJoCo run option")


def _numbers(name: str, value: Any, *, inf: bool = False) -> float | FloatArray:
    """A number or array of numbers >= 0 (finite, or +inf with ``inf``), in the shape given (the
    run checks it against the hand).
    """
    arr = np.asarray(as_real_array(name, value), dtype=np.float64)
    bad = ~(np.isfinite(arr) | (inf & (arr == np.inf))) | (arr < 0.0)
    if np.any(bad):
        expected = "values >= 0 (+inf: no limit)" if inf else "finite values >= 0"
        raise GraspError(name, expected, describe(value))
    return float(arr) if arr.ndim == 0 else read_only(arr)
