r"""Multi-finger hands: Pinocchio models, fingertips, finger joint groups and their kinematics.

Frames and conventions
----------------------
- The model's root frame (Pinocchio's ``universe``) is the **palm frame**: every position,
  Jacobian, force and gravity vector of this module is expressed in it.
- Gravity is ``model.gravity`` in the palm frame, settable with :attr:`Hand.gravity` (default
  (0, 0, −9.81) m/s², i.e. the palm frame's z axis pointing up). Rotate it when the palm turns.
- A fingertip frame is the centre of a spherical pad of radius :attr:`Hand.pad_radius`. With the
  object's **inward** unit normal n at a contact, the contact point is (:meth:`Hand.contact_points`)

  .. math:: c_i = x_i + r_i n_i .

- Finger i's joints are read from the kinematic tree (the chain from its fingertip frame to the
  root). Only 1-DoF joints (nq = nv) are supported, so index groups are valid in q and in v.

Three orders
------------
- **Model order** (:attr:`Hand.joint_names`, Pinocchio's depth-first order of the URDF tree):
  every q, dq, τ and per-joint array of the library. For the Allegro: index ``joint_0.0 … 3.0``,
  **thumb** ``joint_12.0 … 15.0``, middle ``joint_4.0 … 7.0``, ring ``joint_8.0 … 11.0``.
- **Finger order** (:attr:`Hand.fingers`, the registry's): fingertips, targets, forces, contacts.
  For the Allegro: index, middle, ring, thumb.
- **Driver order** (:attr:`Hand.driver_joints`, the registry's ``driver_joints``): what the
  hand's driver publishes; the Allegro driver sends ``joint_0.0 … joint_15.0`` (index, middle,
  ring, thumb). :meth:`Hand.joint_order` maps it: ``order[k]`` is the model index of the
  driver's k-th joint, :math:`q_{driver} = q_{model}[order]`; the controller takes it as
  ``joint_order=`` (:class:`~handctrl.control.HandController`).

Fingers in contact: :meth:`Hand.subset` keeps some fingers (in a given order) on the same model;
the joints of the others are :attr:`Hand.idle_joints` (held in joint space by the controller).

Hands ship in ``robots/`` as a registry (one YAML file per hand, read by
:mod:`handctrl.hand.registry` into a :class:`~handctrl.hand.HandSpec`, which
:meth:`Hand.from_spec` turns into a hand); a hand from elsewhere is built with
:meth:`Hand.from_urdf`. The fingers' joints are read by :mod:`handctrl.hand.tree`. One Pinocchio
``Data`` is reused by every call, so a :class:`Hand` is not thread-safe (the controller keeps its
own ``Data``).
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from handctrl._validation import (
    FloatArray,
    as_choice,
    as_float_array,
    as_int,
    as_per_contact,
    as_unit_vectors,
    as_vector3,
    as_vectors,
    describe,
    read_only,
)
from handctrl.errors import ConfigError, GraspError
from handctrl.hand.registry import GraspHint, HandSpec, example_robot_data_share, hand_spec
from handctrl.hand.tree import finger_joint_groups, fingertip_names

__all__ = ["Hand"]

#: Tolerance [rad] of the joint-limit check of the default and pre-grasp poses.
_LIMIT_TOL = 1e-9


def _load_urdf(path: Any, package_dirs: Any) -> tuple[pin.Model, pin.GeometryModel, Any]:
    """Pinocchio's (model, collision, visual) of a URDF; meshes resolve through ``package_dirs``
    (default: example-robot-data's ``share`` folder).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise GraspError("path", "a URDF file path (str or os.PathLike)", describe(path))
    if not os.path.isfile(path):
        raise GraspError(
            "path", "an existing URDF file", str(path), detail=f"no such file {str(path)!r}"
        )
    if package_dirs is None:
        dirs = [str(example_robot_data_share())]
    else:
        dirs = [str(p) for p in ([package_dirs] if isinstance(package_dirs, str) else package_dirs)]
    try:
        return pin.buildModelsFromUrdf(str(path), package_dirs=dirs)
    except (ValueError, RuntimeError, OSError) as exc:
        raise GraspError(
            "path",
            "a loadable URDF file",
            str(path),
            detail=f"cannot load the URDF {str(path)!r}: {exc}",
        ) from None


def _names(fingers: Any, n: int) -> tuple[str, ...]:
    """``fingers`` as n distinct finger names, or a GraspError naming ``fingers``."""
    if not isinstance(fingers, (list, tuple)) or not all(isinstance(f, str) for f in fingers):
        raise GraspError("fingers", f"a list of {n} names (strings)", describe(fingers))
    if len(fingers) != n:
        raise GraspError("fingers", f"{n} names (one per fingertip)", str(len(fingers)))
    if len(set(fingers)) != n:
        repeated = sorted({f for f in fingers if fingers.count(f) > 1})
        raise GraspError("fingers", "distinct names", f"{repeated} repeated")
    return tuple(fingers)


class Hand:
    r"""A fixed-base multi-finger hand with one fingertip (pad centre) frame per finger.

    Parameters
    ----------
    model
        The Pinocchio model (fixed base; 1-DoF joints only).
    fingertips
        Fingertip frame names, one per finger.
    fingers
        Finger names (default ``finger0, finger1, …``).
    pad_radius
        Fingertip pad radius [m], scalar or one per finger.
    visual_model, collision_model
        Pinocchio ``GeometryModel`` s for the viewer (optional).
    q_default, q_pregrasp
        Joint configurations (nq,) [rad]; default: the middle of the joint range.
    torque_limits
        Symmetric actuator limits |τ_k| <= τ_max,k (nv,) or scalar [N·m]; default: the model's
        effort limits.
    name
        A label.
    grasp_hint
        An optional :class:`~handctrl.hand.GraspHint`.
    driver_joints
        The joint names in the order the hand's driver publishes and expects them (all of
        :attr:`joint_names`, once each), or None; :meth:`joint_order` with no argument maps it.
    """

    def __init__(
        self,
        model: pin.Model,
        fingertips: Any,
        *,
        fingers: Any = None,
        pad_radius: Any = 0.0,
        visual_model: pin.GeometryModel | None = None,
        collision_model: pin.GeometryModel | None = None,
        q_default: Any = None,
        q_pregrasp: Any = None,
        torque_limits: Any = None,
        name: str = "hand",
        grasp_hint: GraspHint | None = None,
        driver_joints: Any = None,
    ) -> None:
        if not isinstance(model, pin.Model):
            raise GraspError("model", "a pinocchio.Model", describe(model))
        if model.nq != model.nv:
            raise GraspError(
                "model",
                "only 1-DoF joints (nq == nv)",
                f"nq = {model.nq}, nv = {model.nv}",
            )
        tips = fingertip_names(model, fingertips)
        n = len(tips)
        names = tuple(f"finger{i}" for i in range(n)) if fingers is None else _names(fingers, n)
        if not isinstance(name, str):
            raise GraspError("name", "a string", describe(name))
        self._model = model
        self._data = model.createData()
        self._visual_model = visual_model
        self._collision_model = collision_model
        self._name = str(name)
        self._fingertips = tips
        self._fingers = names
        self._tip_ids = tuple(int(model.getFrameId(t)) for t in tips)
        self._finger_joints, self._common_joints = finger_joint_groups(model, self._tip_ids, tips)
        on_chains = {int(k) for g in self._finger_joints for k in g} | set(self._common_joints)
        self._idle_joints = tuple(k for k in range(model.nv) if k not in on_chains)
        self._idle_fingers: tuple[str, ...] = ()
        self._pad_radius = read_only(as_per_contact("pad_radius", pad_radius, n, minimum=0.0))
        self._lower = read_only(model.lowerPositionLimit)
        self._upper = read_only(model.upperPositionLimit)
        mid = np.where(
            np.isfinite(self._lower + self._upper), 0.5 * (self._lower + self._upper), 0.0
        )
        self._q_default = self._pose("q_default", mid if q_default is None else q_default)
        self._q_pregrasp = (
            self._q_default if q_pregrasp is None else self._pose("q_pregrasp", q_pregrasp)
        )
        limits = model.effortLimit if torque_limits is None else torque_limits
        self._torque_limits = read_only(
            as_per_contact(
                "torque_limits", limits, model.nv, minimum=0.0, strict=True, allow_inf=True
            )
        )
        self.grasp_hint = grasp_hint
        self._driver_joints: tuple[str, ...] | None = None
        if driver_joints is not None:
            self.joint_order(driver_joints, "driver_joints")  # validated
            self._driver_joints = tuple(driver_joints)

    def _pose(self, label: str, q: Any) -> FloatArray:
        """A configuration within the joint limits, read-only, or a GraspError naming the joint."""
        arr = self.check_q(q, label)
        outside = (arr < self._lower - _LIMIT_TOL) | (arr > self._upper + _LIMIT_TOL)
        if np.any(outside):
            k = int(np.flatnonzero(outside)[0])
            raise GraspError(
                label,
                "within the joint limits",
                f"{arr[k]:g}",
                detail=f"joint {self.joint_names[k]!r} = {arr[k]:g} rad is "
                f"outside [{self._lower[k]:g}, {self._upper[k]:g}]",
            )
        return read_only(arr)

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def from_urdf(
        cls,
        path: Any,
        fingertips: Any = None,
        *,
        tips: Any = None,
        package_dirs: Any = None,
        **kwargs: Any,
    ) -> Hand:
        r"""A hand from a URDF file: one fingertip frame per finger, the constructor's keywords.

        Parameters
        ----------
        path
            The URDF file (str or path).
        fingertips
            Fingertip frame names, one per finger (the original spelling; positional).
        tips
            The same, or a mapping ``{finger name: fingertip frame}`` that names the fingers
            too (then ``fingers=`` must not be given). Give ``tips`` or ``fingertips``.
        package_dirs
            Where ``package://`` mesh URIs resolve (default: the ``share`` folder of
            example-robot-data, so ``package://example-robot-data/...`` works).
        kwargs
            The constructor's keywords: ``pad_radius`` [m] (the tip frame is the pad centre),
            ``fingers``, ``q_default``, ``q_pregrasp``, ``torque_limits`` [N·m], ``name``,
            ``grasp_hint``, ``driver_joints``.

        Examples
        --------
        The three-finger hand of ``robots/`` (robots/README.md has the full walk-through):

        >>> from handctrl.hand import Hand, robots_dir
        >>> hand = Hand.from_urdf(
        ...     robots_dir() / "trifinger.urdf",
        ...     tips={"f0": "finger0_tip_link", "f120": "finger120_tip_link",
        ...           "f240": "finger240_tip_link"},
        ...     pad_radius=0.0095,
        ... )
        >>> hand.fingers, hand.nv
        (('f0', 'f120', 'f240'), 9)
        """
        if (tips is None) == (fingertips is None):
            raise GraspError(
                "tips",
                "the fingertip frames, as tips= (or the positional fingertips)",
                "both" if tips is not None else "neither",
            )
        frames = fingertips if tips is None else tips
        if isinstance(frames, dict):
            if "fingers" in kwargs:
                raise GraspError(
                    "fingers", "no fingers= when tips is a mapping (it names them)", "both"
                )
            kwargs["fingers"] = list(frames)
            frames = list(frames.values())
        model, collision, visual = _load_urdf(path, package_dirs)
        return cls(model, frames, visual_model=visual, collision_model=collision, **kwargs)

    @classmethod
    def from_spec(cls, spec: HandSpec) -> Hand:
        """A hand from a registry entry (:func:`~handctrl.hand.hand_spec`): load its URDF, check
        each finger's joints against the kinematic tree and set the entry's poses and limits.
        """
        model, collision, visual = _load_urdf(spec.urdf, None)
        if spec.driver_joints is not None:
            names = [model.names[j] for j in range(1, model.njoints)]
            if sorted(spec.driver_joints) != sorted(names):
                raise ConfigError(
                    f"expected each of the model's joints {names} once, "
                    f"got {list(spec.driver_joints)}",
                    file=spec.file,
                    field="driver_joints",
                )
        tips = fingertip_names(model, [f.tip for f in spec.fingers])
        groups, _ = finger_joint_groups(model, tuple(int(model.getFrameId(t)) for t in tips), tips)
        joint_names = [model.names[j] for j in range(1, model.njoints)]
        lower, upper = model.lowerPositionLimit, model.upperPositionLimit
        q_default = np.where(np.isfinite(lower + upper), 0.5 * (lower + upper), 0.0)
        q_pregrasp = np.array(q_default)
        for i, (finger, cols) in enumerate(zip(spec.fingers, groups, strict=True)):
            got = [joint_names[k] for k in cols]
            if got != list(finger.joints):
                raise ConfigError(
                    f"finger {finger.name!r} lists joints {list(finger.joints)}, "
                    f"the kinematic tree has {got}",
                    file=spec.file,
                    field=f"fingers[{i}].joints",
                )
            q_default[cols] = finger.q_default
            q_pregrasp[cols] = finger.q_pregrasp
        return cls(
            model,
            tips,
            fingers=[f.name for f in spec.fingers],
            pad_radius=spec.pad_radius,
            visual_model=visual,
            collision_model=collision,
            q_default=q_default,
            q_pregrasp=q_pregrasp,
            torque_limits=spec.torque_limit,
            name=spec.name,
            grasp_hint=spec.grasp,
            driver_joints=spec.driver_joints,
        )

    @classmethod
    def from_registry(cls, name: str) -> Hand:
        """A hand of the registry in ``robots/`` (see :func:`~handctrl.hand.known_hands`);
        unknown names raise a GraspError listing the known ones.
        """
        return cls.from_spec(hand_spec(name))

    @classmethod
    def allegro(cls, side: str = "right") -> Hand:
        """The Wonik Allegro hand (example-robot-data), fingers index, middle, ring, thumb;
        torque limits ±0.7 N·m (the URDF says 15).
        """
        return cls.from_registry(f"allegro_{as_choice('side', side, ('right', 'left'))}")

    @classmethod
    def trifinger(cls) -> Hand:
        """The three-finger, 3-DoF-per-finger hand of ``robots/trifinger.urdf``."""
        return cls.from_registry("trifinger")

    def with_tips_at(
        self, q: Any, points: Any, *, suffix: str = "_point", name: str | None = None
    ) -> Hand:
        r"""A copy of this hand whose fingertip frames are the given points, fixed to the distal
        links (the frames' parent joints), with pad radius 0.

        ``points`` (n, 3) [m] are palm-frame positions at the configuration ``q`` (e.g. the
        contact points :math:`x_i + r_i n_i`, or any point of a pad); the new frames, named
        ``<tip><suffix>``, ride with the pads as q changes. The model is copied (this hand's is
        untouched); fingers, poses, limits and the driver order are kept; ``name`` defaults to
        ``<name>@points``.
        """
        qq = self.check_q(q)
        pts = as_vectors("points", points, rows=self.n, per="point per finger")
        model = pin.Model(self._model)
        data = model.createData()
        pin.framesForwardKinematics(model, data, qq)
        names = []
        for i, fid in enumerate(self._tip_ids):
            frame = model.frames[fid]
            local = pin.SE3(np.eye(3), data.oMf[fid].actInv(pts[i]))
            tip = f"{self._fingertips[i]}{suffix}"
            model.addFrame(
                pin.Frame(
                    tip, frame.parentJoint, fid, frame.placement * local, pin.FrameType.OP_FRAME
                )
            )
            names.append(tip)
        out = Hand(
            model,
            names,
            fingers=self._fingers,
            q_default=self._q_default,
            q_pregrasp=self._q_pregrasp,
            torque_limits=self._torque_limits,
            name=f"{self._name}@points" if name is None else name,
            driver_joints=self._driver_joints,
        )
        out._idle_fingers = self._idle_fingers
        return out

    # -- read-only description ----------------------------------------------------------------
    model = property(lambda self: self._model, doc="The Pinocchio model.")
    data = property(lambda self: self._data, doc="The one Pinocchio Data every call reuses.")
    visual_model = property(lambda self: self._visual_model, doc="Visual GeometryModel or None.")
    collision_model = property(
        lambda self: self._collision_model, doc="Collision GeometryModel or None."
    )
    name = property(lambda self: self._name, doc="The hand's name.")
    fingertips = property(lambda self: self._fingertips, doc="Fingertip frame names (n,).")
    fingers = property(lambda self: self._fingers, doc="Finger names (n,).")
    tip_frame_ids = property(lambda self: self._tip_ids, doc="Fingertip frame ids (n,).")
    finger_joints = property(
        lambda self: self._finger_joints,
        doc="Per finger, the indices of its own joints in q and v.",
    )
    common_joints = property(
        lambda self: self._common_joints,
        doc="Joints shared by several fingers (e.g. a wrist), usually ().",
    )
    pad_radius = property(lambda self: self._pad_radius, doc="Pad radius per finger (n,) [m].")
    q_default = property(lambda self: self._q_default, doc="Default configuration (nq,) [rad].")
    q_pregrasp = property(lambda self: self._q_pregrasp, doc="Pre-grasp configuration (nq,).")
    torque_limits = property(lambda self: self._torque_limits, doc="|τ| limits (nv,) [N·m].")
    lower = property(lambda self: self._lower, doc="Lower joint limits (nq,) [rad].")
    upper = property(lambda self: self._upper, doc="Upper joint limits (nq,) [rad].")

    @property
    def n(self) -> int:
        """Number of fingers."""
        return len(self._fingertips)

    @property
    def nq(self) -> int:
        """Number of configuration variables (= :attr:`nv`)."""
        return int(self._model.nq)

    @property
    def nv(self) -> int:
        """Number of joint velocities (= :attr:`nq`)."""
        return int(self._model.nv)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names in the model's (Pinocchio's) q order (nq,): the order of every q, dq,
        τ and per-joint array of this library. For the Allegro: index, thumb, middle, ring
        (``joint_0.0 … 3.0, joint_12.0 … 15.0, joint_4.0 … 11.0``), while its fingers are
        listed index, middle, ring, thumb and its driver publishes ``joint_0.0 … joint_15.0``
        (:meth:`joint_order`).
        """
        return tuple(self._model.names[j] for j in range(1, self._model.njoints))

    @property
    def driver_joints(self) -> tuple[str, ...] | None:
        """The joint names in the driver's order (from the registry's ``driver_joints``), or
        None when the hand does not declare one.
        """
        return self._driver_joints

    def joint_order(self, names: Any = None, argument: str = "names") -> npt.NDArray[np.int64]:
        r"""The index array mapping a driver's joint order to the model's q order.

        ``order[k]`` is the position in the model's q of the driver's k-th joint
        (``names[k] == joint_names[order[k]]``), so

        .. math:: q_{driver} = q_{model}[\text{order}], \qquad
                  q_{model}[\text{order}] = q_{driver}

        (and the same for dq and τ). :class:`~handctrl.control.HandController` takes it as
        ``joint_order=`` so that ``step(q, dq)`` reads and returns the driver's order.

        Parameters
        ----------
        names
            Every joint name of :attr:`joint_names`, once each, in the driver's order; None:
            :attr:`driver_joints` (the registry's, e.g. the Allegro's ``joint_0.0 …
            joint_15.0``).
        argument
            The argument name error messages use.

        Raises
        ------
        GraspError
            Naming an unknown, repeated or missing joint.
        """
        if names is None:
            if self._driver_joints is None:
                raise GraspError(
                    argument,
                    "the driver's joint names (the hand declares no driver_joints)",
                    "None",
                )
            names = self._driver_joints
        if isinstance(names, str) or not isinstance(names, (list, tuple, np.ndarray)):
            raise GraspError(argument, f"a list of {self.nq} joint names", describe(names))
        given = list(names)
        if not all(isinstance(j, str) for j in given):
            raise GraspError(argument, "joint names (strings)", describe(names))
        index = {j: k for k, j in enumerate(self.joint_names)}
        unknown = [j for j in given if j not in index]
        if unknown:
            raise GraspError(
                argument,
                f"joint names of {self._name}",
                repr(unknown[0]),
                detail=f"no joint named {unknown[0]!r} in {self._name} "
                f"(joints: {', '.join(self.joint_names)})",
            )
        repeated = sorted({j for j in given if given.count(j) > 1})
        if repeated:
            raise GraspError(argument, "each joint once", f"{repeated[0]!r} repeated")
        missing = [j for j in self.joint_names if j not in set(given)]
        if missing:
            raise GraspError(argument, f"all {self.nq} joints", f"{missing} missing")
        order = np.array([index[j] for j in given], dtype=np.int64)
        order.setflags(write=False)
        return order

    # -- fingers ------------------------------------------------------------------------------
    @property
    def idle_joints(self) -> tuple[int, ...]:
        """Joints on no fingertip's chain (nq indices): the fingers left out by :meth:`subset`
        (or by a URDF read with fewer tips than fingers). The controller holds them with a
        joint-space posture law; no fingertip law acts on them.
        """
        return self._idle_joints

    @property
    def idle_fingers(self) -> tuple[str, ...]:
        """Names of the fingers :meth:`subset` left out (their joints are :attr:`idle_joints`)."""
        return self._idle_fingers

    def finger_indices(self, fingers: Any, argument: str = "fingers") -> tuple[int, ...]:
        """Indices into :attr:`fingers` of a non-empty list of distinct finger names (a
        GraspError naming ``argument`` and the unknown or repeated finger otherwise).
        """
        if isinstance(fingers, str) or not isinstance(fingers, (list, tuple)):
            raise GraspError(
                argument, f"a list of finger names of {self._fingers}", describe(fingers)
            )
        given = list(fingers)
        if not given or not all(isinstance(f, str) for f in given):
            raise GraspError(
                argument, f"a non-empty list of names of {self._fingers}", describe(fingers)
            )
        for f in given:
            if f not in self._fingers:
                raise GraspError(argument, f"fingers of {self._name} {self._fingers}", repr(f))
        repeated = sorted({f for f in given if given.count(f) > 1})
        if repeated:
            raise GraspError(argument, "each finger once", f"{repeated[0]!r} repeated")
        return tuple(self._fingers.index(f) for f in given)

    def subset(self, fingers: Any) -> Hand:
        """The hand with only ``fingers`` in contact, in that order (e.g. ``["thumb", "index",
        "middle"]``): same Pinocchio model (so the same gravity), pad radii, poses and limits;
        the other fingers' joints become :attr:`idle_joints` (:attr:`idle_fingers` names them)
        and the grasp hint keeps the chosen fingers' directions.
        """
        idx = self.finger_indices(fingers)
        hint = self.grasp_hint
        if hint is not None:
            hint = replace(hint, directions=read_only(hint.directions[list(idx)]))
        sub = Hand(
            self._model,
            [self._fingertips[i] for i in idx],
            fingers=[self._fingers[i] for i in idx],
            pad_radius=self._pad_radius[list(idx)],
            visual_model=self._visual_model,
            collision_model=self._collision_model,
            q_default=self._q_default,
            q_pregrasp=self._q_pregrasp,
            torque_limits=self._torque_limits,
            name=self._name,
            grasp_hint=hint,
            driver_joints=self._driver_joints,
        )
        chosen = set(idx)
        sub._idle_fingers = self._idle_fingers + tuple(
            f for i, f in enumerate(self._fingers) if i not in chosen
        )
        return sub

    @property
    def velocity_limits(self) -> FloatArray:
        """The model's joint velocity limits (nv,) [rad/s] (inf where unset)."""
        v = np.array(self._model.velocityLimit, dtype=np.float64)
        v[v <= 0] = np.inf
        return read_only(v)

    @property
    def gravity(self) -> FloatArray:
        """Gravity in the palm frame (3,) [m/s²]; setting it changes :meth:`gravity_torques`."""
        return read_only(self._model.gravity.linear)

    @gravity.setter
    def gravity(self, value: Any) -> None:
        self._model.gravity = pin.Motion(as_vector3("gravity", value), np.zeros(3))

    # -- kinematics ---------------------------------------------------------------------------
    def check_q(self, q: Any, name: str = "q") -> FloatArray:
        """``q`` as a finite (nq,) array, or a GraspError naming ``name``."""
        arr = as_float_array(name, q)
        if arr.shape != (self.nq,):
            raise GraspError(name, f"shape ({self.nq},) for {self._name}", f"shape {arr.shape}")
        return arr

    def fingertip_positions(self, q: Any) -> FloatArray:
        """Fingertip (pad centre) positions x_i in the palm frame, (n, 3) [m]."""
        qq = self.check_q(q)
        pin.forwardKinematics(self._model, self._data, qq)
        return np.array(
            [
                pin.updateFramePlacement(self._model, self._data, f).translation
                for f in self._tip_ids
            ]
        )

    def fingertip_jacobians(self, q: Any) -> FloatArray:
        r"""Translational fingertip Jacobians :math:`\dot x_i = J_i \dot q` (LOCAL_WORLD_ALIGNED),
        (n, 3, nv); finger i's block is non-zero only in its joint columns.
        """
        qq = self.check_q(q)
        pin.computeJointJacobians(self._model, self._data, qq)
        pin.updateFramePlacements(self._model, self._data)
        return np.array(
            [
                pin.getFrameJacobian(self._model, self._data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
                for f in self._tip_ids
            ]
        )

    def finger_jacobian(self, q: Any, finger: int | str) -> FloatArray:
        """Finger ``finger`` 's Jacobian over its own joints only, (3, n_i)."""
        i = self._finger_index(finger)
        return self.fingertip_jacobians(q)[i][:, self._finger_joints[i]]

    def gravity_torques(self, q: Any) -> FloatArray:
        r"""Gravity torques g(q) (nv,) [N·m]: the joint torque that holds the hand still."""
        qq = self.check_q(q)
        return np.array(pin.computeGeneralizedGravity(self._model, self._data, qq))

    def contact_points(self, q: Any, normals: Any) -> FloatArray:
        r"""Contact points :math:`c_i = x_i + r_i n_i` for inward object normals n_i (n, 3)."""
        nrm = as_unit_vectors("normals", normals)
        if nrm.shape != (self.n, 3):
            raise GraspError(
                "normals", f"shape ({self.n}, 3), one per finger", f"shape {nrm.shape}"
            )
        return self.fingertip_positions(q) + self._pad_radius[:, None] * nrm

    def clip(self, q: Any) -> FloatArray:
        """``q`` clipped into the joint limits."""
        return np.clip(self.check_q(q), self._lower, self._upper)

    def _finger_index(self, finger: int | str) -> int:
        """The index of ``finger`` (a name of :attr:`fingers` or an index in [0, n))."""
        if isinstance(finger, str):
            if finger not in self._fingers:
                raise GraspError("finger", f"one of {self._fingers}", repr(finger))
            return self._fingers.index(finger)
        return as_int("finger", finger, minimum=0, maximum=self.n - 1)

    def __repr__(self) -> str:
        groups = ", ".join(
            f"{f}:{len(g)}" for f, g in zip(self._fingers, self._finger_joints, strict=True)
        )
        idle = f", idle={list(self._idle_fingers)}" if self._idle_fingers else ""
        return f"Hand({self._name!r}, nq={self.nq}, fingers=[{groups}]{idle})"
