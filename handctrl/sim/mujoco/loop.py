r"""The MuJoCo control loop, tick by tick, and its contact monitor.

At every MuJoCo step (the control period) :func:`control_loop` applies the push (if any) to the
object, reads the hand's joint state in Pinocchio's order (``scene.qpos_index``, by name), adds
the sensor noise, calls :meth:`HandController.step`, writes the torques (delayed by the latency)
to the motors and steps the engine; then :class:`ContactMonitor` copies what the engine says of
the contacts into preallocated arrays. Nothing is computed per tick that can be computed after
the run: :meth:`ContactMonitor.finish` turns the raw record into each finger's force on the object
(palm frame), its use of the friction cone :math:`|f_t|/(\mu f_n)`, the sliding velocity of the
pad on the object's surface (object frame) and the contact points on the object, all vectorised
over the ticks. Nothing is measured here: the :class:`~handctrl.sim.mujoco.result.Recording`
goes to :meth:`MujocoResult.from_recording
<handctrl.sim.mujoco.result.MujocoResult.from_recording>`.

Contact frame (MuJoCo): rows of ``contact.frame`` are the normal (from geom 1 to geom 2) and two
tangents; with elliptic cones and ``condim`` 4 the constraint rows at ``efc_address`` are the
normal force, the two friction forces and the torsional one, and ``efc_vel`` holds the relative
velocities along the same rows (the tangential ones are the sliding velocity at the contact).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from handctrl._validation import FloatArray
from handctrl.sim.mujoco.result import Push, Recording
from handctrl.sim.mujoco.scene import MujocoScene, from_mujoco_quaternion, require_mujoco
from handctrl.theory.friction import normal_parts
from handctrl.theory.spatial import quaternion_to_matrix

if TYPE_CHECKING:
    from handctrl.control.controller import HandController

__all__ = ["ContactMonitor", "ContactRecord", "control_loop"]

_ROWS = 3  # constraint rows read per contact: normal and the two tangential directions


class ContactRecord:
    """Per-tick contact quantities of a run (T ticks, n fingers), computed by
    :meth:`ContactMonitor.finish`.

    Attributes
    ----------
    force
        (T, n, 3) [N] each finger's force on the object, palm frame.
    cone_ratio
        (T, n) |f_t| / (μ f_n) (0 without contact).
    slip_velocity
        (T, n, 3) [m/s] the sliding velocity of the pad's material point relative to the object's,
        at the contact, in the object frame (tangential; rolling does not enter it).
    contact_point
        (T, n, 3) [m] the contact point in the object frame (nan without contact).
    in_contact
        (T, n) whether the pad touches the object.
    overflow
        Ticks with more pad–object contacts than the monitor has slots (their extra contacts are
        left out).
    """

    def __init__(
        self,
        force: FloatArray,
        cone_ratio: FloatArray,
        slip_velocity: FloatArray,
        contact_point: FloatArray,
        in_contact: np.ndarray,
        overflow: int,
    ) -> None:
        self.force, self.cone_ratio, self.slip_velocity = force, cone_ratio, slip_velocity
        self.contact_point, self.in_contact, self.overflow = contact_point, in_contact, overflow


class ContactMonitor:
    """What the engine says of the contacts between the pads and the object, tick by tick.

    Parameters
    ----------
    scene
        The scene the loop runs (friction contacts: MuJoCo's contacts between the pads and the
        object; sticky contacts: the connect constraints, whose normal is the placement's).
    ticks
        The number of ticks to record with :meth:`record` (0: only :meth:`read`).
    """

    def __init__(self, scene: MujocoScene, ticks: int = 0) -> None:
        mujoco = require_mujoco()
        self.scene = scene
        n = scene.hand.n
        self.n = n
        self.pad_of = {g: i for i, g in enumerate(scene.pad_geoms)}
        self.lookup = np.full(scene.model.ngeom, -1, dtype=np.int64)  # geom id → finger or −1
        self.lookup[list(scene.pad_geoms)] = np.arange(n)
        self.eq_type = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        self.eq_ids = np.array(
            [
                mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_EQUALITY, f"stick_{f}")
                for f in scene.hand.fingers
            ]
        )
        self.normals = scene.placement.normals  # (n, 3) object frame, inward
        self.slots = 2 * n + 2  # contacts recorded per tick
        self.overflow = 0
        s, T = self.slots, max(int(ticks), 0)
        self.count = np.zeros(T, dtype=np.int64)
        self.geom = np.full((T, s, 2), -1, dtype=np.int64)
        self.address = np.full((T, s), -1, dtype=np.int64)
        self.frame = np.zeros((T, s, 9))
        self.pos = np.zeros((T, s, 3))
        self.efc_rows = 4 * s + 8  # constraint rows kept per tick (raw, as the engine has them)
        self.efc_force = np.zeros((T, self.efc_rows))
        self.efc_vel = np.zeros((T, self.efc_rows))
        self._rows = np.arange(_ROWS)
        self._sticky = np.zeros((T, n, 3)) if scene.contact == "sticky" else None

    # -- the fast path: raw copies per tick, the work after the run ----------------------------
    def record(self, data: Any, k: int) -> None:
        """Copy tick k's contacts (geoms, frames, points, constraint forces and velocities): a few
        memory copies, no arithmetic (that is :meth:`finish`'s).
        """
        if self._sticky is not None:
            self._read_sticky(data, self._sticky[k], np.zeros(self.n))
            return
        nc = data.ncon
        if nc == 0:
            return
        con = data.contact
        if nc > self.slots:
            self._record_some(data, con, k)
            return
        self.count[k] = nc
        self.geom[k, :nc] = con.geom
        self.address[k, :nc] = con.efc_address
        self.frame[k, :nc] = con.frame
        self.pos[k, :nc] = con.pos
        ne = data.nefc
        if ne <= self.efc_rows:
            self.efc_force[k, :ne] = data.efc_force
            self.efc_vel[k, :ne] = data.efc_vel
        else:  # more constraint rows than the buffer: keep the contacts' rows only
            self._compact_rows(data, k, nc)

    def _record_some(self, data: Any, con: Any, k: int) -> None:
        """More contacts than slots: keep the pad–object ones (the rest does not touch the
        object's fingers), up to the slots.
        """
        keep = self._pad_contacts(con.geom)
        if len(keep) > self.slots:
            self.overflow += 1
            keep = keep[: self.slots]
        m = len(keep)
        self.count[k] = m
        self.geom[k, :m] = con.geom[keep]
        self.address[k, :m] = con.efc_address[keep]
        self.frame[k, :m] = con.frame[keep]
        self.pos[k, :m] = con.pos[keep]
        self._compact_rows(data, k, m)

    def _compact_rows(self, data: Any, k: int, m: int) -> None:
        """Store the constraint rows of tick k's m recorded contacts at rows 3j … 3j + 2."""
        adr = self.address[k, :m]
        rows = np.maximum(adr, 0)[:, None] + self._rows
        self.efc_force[k, : _ROWS * m] = data.efc_force[rows].ravel()
        self.efc_vel[k, : _ROWS * m] = data.efc_vel[rows].ravel()
        self.address[k, :m] = np.where(adr >= 0, _ROWS * np.arange(m), -1)

    def _pad_contacts(self, geom: np.ndarray) -> np.ndarray:
        """Indices of the contacts between a pad and the object."""
        obj = self.scene.object_geom
        pad = np.where(geom[:, 1] == obj, self.lookup[geom[:, 0]], -1)
        pad = np.where(geom[:, 0] == obj, self.lookup[geom[:, 1]], pad)
        return np.flatnonzero(pad >= 0)

    def finish(self, rotation: FloatArray, position: FloatArray) -> ContactRecord:
        """The per-tick quantities of :class:`ContactRecord` from the raw record, given the
        object's rotation matrices (T, 3, 3) and centre positions (T, 3) (palm frame).
        """
        T, n = len(self.count), self.n
        if self._sticky is not None:
            return self._finish_sticky(rotation, self._sticky)
        obj = self.scene.object_geom
        g1, g2 = self.geom[..., 0], self.geom[..., 1]
        pad = np.where(g2 == obj, self.lookup[np.maximum(g1, 0)], -1)
        pad = np.where(g1 == obj, self.lookup[np.maximum(g2, 0)], pad)
        valid = (pad >= 0) & (self.address >= 0) & (g1 >= 0)
        sign = np.where(g2 == obj, 1.0, -1.0)  # the pad is geom 1: the frame's force acts on 2
        F = self.frame.reshape(T, self.slots, 3, 3)  # rows: normal, tangent 1, tangent 2
        rows = np.clip(self.address, 0, self.efc_rows - _ROWS)[..., None] + self._rows
        tick = np.arange(T)[:, None, None]
        f = np.where(valid[..., None], self.efc_force[tick, rows], 0.0)  # (T, slots, 3)
        v = np.where(valid[..., None], self.efc_vel[tick, rows], 0.0)
        world = sign[..., None] * np.einsum("tsji,tsj->tsi", F, f)  # on the object, palm frame
        vt = np.einsum("tsji,tsj->tsi", F[:, :, 1:], v[..., 1:])  # geom 2 relative to geom 1
        v_obj = -sign[..., None] * np.einsum("tab,tsa->tsb", rotation, vt)  # pad rel. object
        tt, ss = np.nonzero(valid)
        idx = tt * n + pad[tt, ss]
        force = np.zeros((T * n, 3))
        np.add.at(force, idx, world[tt, ss])
        mu = self.scene.mu[pad[tt, ss]]
        fn = f[tt, ss, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(fn > 1e-12, np.hypot(f[tt, ss, 1], f[tt, ss, 2]) / (mu * fn), 0.0)
        ratio = np.zeros(T * n)
        np.maximum.at(ratio, idx, r)
        slip = np.zeros((T * n, 3))
        np.add.at(slip, idx, v_obj[tt, ss])
        touching = np.zeros(T * n, dtype=bool)
        touching[idx] = True
        point = np.full((T * n, 3), np.nan)
        rel = np.einsum("tab,tsa->tsb", rotation, self.pos - position[:, None, :])
        point[idx] = rel[tt, ss]  # the last slot of a finger wins (one contact per pad)
        return ContactRecord(
            force.reshape(T, n, 3),
            ratio.reshape(T, n),
            slip.reshape(T, n, 3),
            point.reshape(T, n, 3),
            touching.reshape(T, n),
            self.overflow,
        )

    def _finish_sticky(self, rotation: FloatArray, force: FloatArray) -> ContactRecord:
        """Sticky contacts: the connect forces (T, n, 3), their cone use, no sliding."""
        T, n = force.shape[:2]
        nrm = np.einsum("tab,ib->tia", rotation, self.normals)
        fn, ft = normal_parts(force, nrm)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(fn > 1e-9, ft / (self.scene.mu * np.maximum(fn, 1e-300)), np.inf)
        points = np.broadcast_to(self.scene.placement.grasp.points, (T, n, 3)).copy()
        return ContactRecord(force, ratio, np.zeros((T, n, 3)), points, fn > 1e-9, 0)

    # -- one tick at a time (kept for callers that read a live MjData) -------------------------
    def read(self, data: Any, force: FloatArray, ratio: FloatArray, slip: FloatArray) -> None:
        """Write this tick's forces (n, 3) [N], cone use (n,) and sliding speed (n,) [m/s]."""
        force[:] = 0.0
        ratio[:] = 0.0
        slip[:] = 0.0
        if self.scene.contact == "sticky":
            self._read_sticky(data, force, ratio)
            return
        nc = data.ncon
        if nc == 0:
            return
        con = data.contact
        keep = self._pad_contacts(con.geom[:nc])
        keep = keep[con.efc_address[keep] >= 0]
        if keep.size == 0:
            return
        geom, adr = con.geom[keep], con.efc_address[keep]
        pad = np.where(geom[:, 1] == self.scene.object_geom, self.lookup[geom[:, 0]], -1)
        pad = np.where(pad < 0, self.lookup[geom[:, 1]], pad)
        sign = np.where(geom[:, 1] == self.scene.object_geom, 1.0, -1.0)
        rows = adr[:, None] + self._rows
        f, v = data.efc_force[rows], data.efc_vel[rows]
        F = con.frame[keep].reshape(-1, 3, 3)
        np.add.at(force, pad, sign[:, None] * np.einsum("sji,sj->si", F, f))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(
                f[:, 0] > 1e-12, np.hypot(f[:, 1], f[:, 2]) / (con.friction[keep, 0] * f[:, 0]), 0.0
            )
        np.maximum.at(ratio, pad, r)
        np.maximum.at(slip, pad, np.hypot(v[:, 1], v[:, 2]))

    def _read_sticky(self, data: Any, force: FloatArray, ratio: FloatArray) -> None:
        """The connect constraints' forces and their cone use about the rotated normals."""
        s = self.scene
        rows = np.flatnonzero(data.efc_type[: data.nefc] == self.eq_type)
        ids = data.efc_id[rows]
        for i in range(len(self.eq_ids)):
            r = rows[ids == self.eq_ids[i]]
            force[i] = -data.efc_force[r]  # connect residual: pad point − object point
        R = data.xmat[s.object_body].reshape(3, 3)
        fn, ft = normal_parts(force, self.normals @ R.T)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio[:] = np.where(fn > 1e-9, ft / (s.mu * np.maximum(fn, 1e-300)), np.inf)


def control_loop(
    scene: MujocoScene,
    controller: HandController,
    duration: float,
    push: Push | None,
    *,
    sensor_noise: float = 0.0,
    latency: int = 0,
    seed: int = 0,
    target_step: FloatArray | None = None,
    step_time: float = 0.0,
) -> Recording:
    r"""Run ``round(duration / dt)`` ticks of the controller in the scene from the placement.

    Parameters
    ----------
    scene
        The compiled scene (its step dt is the control period).
    controller
        The hand's controller; its gravity compensation must match the scene's gravity.
    duration
        Simulated time [s].
    push
        A push on the object's centre (palm frame), or None.
    sensor_noise
        Standard deviation [rad] of white noise added to each measured joint angle.
    latency
        Ticks between the measurement and the torques reaching the motors (0: the same tick).
    seed
        Seed of the noise.
    target_step, step_time
        Displacement (n, 3) [m] (palm frame) added to the controller's fingertip targets at
        ``step_time`` [s] (:meth:`HandController.update`), or None.

    Returns
    -------
    Recording
        The object's pose, the finger forces, cone use, sliding velocity and torque use per
        tick, with the wall time of the loop and of the controller.
    """
    mujoco = require_mujoco()
    model, data = scene.model, scene.make_data()
    ticks = round(duration / scene.timestep)
    nv = scene.hand.nv
    qi, vi, ai = scene.qpos_index, scene.qvel_index, scene.actuator_index
    ob = scene.object_body
    pos, quat = np.zeros((ticks, 3)), np.zeros((ticks, 4))
    torques = np.zeros((ticks, nv))
    monitor = ContactMonitor(scene, ticks)
    record = monitor.record
    wrench, (k0, k1) = (
        (np.zeros(6), (0, 0)) if push is None else (push.wrench, push.ticks(scene.timestep))
    )
    noise = (
        np.random.default_rng(seed).normal(0.0, sensor_noise, size=(ticks, nv))
        if sensor_noise > 0.0
        else None
    )
    pending = np.zeros((latency + 1, nv))  # torques computed, not yet applied (ring buffer)
    step, tau = controller.step, np.zeros(nv)
    quat0 = np.array(data.xquat[ob])
    xpos, xquat, qpos, ctrl, xfrc = data.xpos, data.xquat, data.qpos, data.ctrl, data.xfrc_applied
    k_step = round(step_time / scene.timestep) if target_step is not None else -1
    stepped = None if target_step is None else controller.targets + target_step
    clock = time.perf_counter
    t_ctrl = 0.0
    wall = clock()
    for k in range(ticks):
        if push is not None:
            xfrc[ob] = wrench if k0 <= k < k1 else 0.0
        if k == k_step:
            controller.update(targets=stepped)
        q = qpos[qi] if noise is None else qpos[qi] + noise[k]
        t0 = clock()
        step(q, data.qvel[vi], out=tau)
        t_ctrl += clock() - t0
        if latency:
            pending[k % (latency + 1)] = tau
            ctrl[ai] = pending[(k + 1) % (latency + 1)]  # computed `latency` ticks ago (0 first)
        else:
            ctrl[ai] = tau
        torques[k] = tau
        mujoco.mj_step(model, data)
        pos[k] = xpos[ob]
        quat[k] = xquat[ob]  # MuJoCo's (w, x, y, z), converted below
        record(data, k)
    wall = clock() - wall
    quaternion = from_mujoco_quaternion(quat)
    R = quaternion_to_matrix(quaternion) if ticks else np.zeros((0, 3, 3))
    contacts = monitor.finish(R, pos)
    limits = np.where(np.isfinite(scene.torque_limits), scene.torque_limits, np.inf)
    return Recording(
        dt=scene.timestep,
        position=pos,
        quaternion=quaternion,
        quaternion0=from_mujoco_quaternion(quat0),
        force=contacts.force,
        cone_ratio=contacts.cone_ratio,
        slip_speed=np.linalg.norm(contacts.slip_velocity, axis=2),
        torque_ratio=np.max(np.abs(torques) / limits, axis=1) if ticks else np.zeros(0),
        wall_time=wall,
        controller_time=t_ctrl,
        slip_velocity=contacts.slip_velocity,
        contact_point=contacts.contact_point,
        in_contact=contacts.in_contact,
        contact_overflow=contacts.overflow,
    )
