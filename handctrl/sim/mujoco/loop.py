r"""The MuJoCo control loop, tick by tick, and its contact monitor.

At every MuJoCo step (the control period) :func:`control_loop` applies the push (if any) to the
object, reads the hand's joint state in Pinocchio's order (``scene.qpos_index``, by name), adds
the sensor noise, calls :meth:`HandController.step`, writes the torques (delayed by the latency)
to the motors and steps the engine; then :class:`ContactMonitor` copies what the engine says of
the contacts into preallocated arrays. With the compiled tick (``backend``), everything a tick
records after ``mj_step`` and the next tick's sample are one call of
:func:`~handctrl.sim.mujoco.kernels.copy_tick` (the monitor's raw views of the contact array, its
record; the NumPy path does the same copies as array operations). Nothing is computed per tick
that can be computed after the run: :meth:`ContactMonitor.finish` turns the raw record into each
finger's force on the object (palm frame), its use of the friction cone :math:`|f_t|/(\mu f_n)`,
the sliding velocity of the pad on the object's surface (object frame) and the contact points on
the object, all vectorised over the ticks. Nothing is measured here: the
:class:`~handctrl.sim.mujoco.result.Recording` goes to :meth:`MujocoResult.from_recording
<handctrl.sim.mujoco.result.MujocoResult.from_recording>`.

Contact frame (MuJoCo): rows of ``contact.frame`` are the normal (from geom 1 to geom 2) and two
tangents; with elliptic cones and ``condim`` 4 the constraint rows at ``efc_address`` are the
normal force, the two friction forces and the torsional one, and ``efc_vel`` holds the relative
velocities along the same rows (the tangential ones are the sliding velocity at the contact).
"""

from __future__ import annotations

import functools
import importlib.util
import time
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from handctrl._validation import FloatArray, as_choice
from handctrl.errors import GraspError
from handctrl.sim.mujoco.result import Push, Recording
from handctrl.sim.mujoco.scene import MujocoScene, from_mujoco_quaternion, require_mujoco
from handctrl.theory.friction import normal_parts
from handctrl.theory.spatial import quaternion_to_matrix

if TYPE_CHECKING:
    from handctrl.control.controller import HandController

__all__ = ["ContactMonitor", "ContactRecord", "control_loop"]

_ROWS = 3  # constraint rows read per contact: normal and the two tangential directions


class _Layout(NamedTuple):
    """Where MuJoCo keeps what the monitor copies in an ``mjContact`` (from a probe)."""

    raw: bool  # pos and frame are 12 consecutive doubles, geom … efc_address consecutive ints
    itemsize: int  # sizeof(mjContact) [bytes]
    span: int  # ints from geom[0] to efc_address
    geom: int  # index of geom[0] among them
    address: int  # index of efc_address


_PROBE = """<mujoco><worldbody>
<body><freejoint/><geom size=".1"/></body>
<body pos=".05 0 0"><freejoint/><geom size=".1"/></body>
<body pos="0 .05 0"><freejoint/><geom size=".1"/></body>
</worldbody></mujoco>"""


def _split(a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``a`` seen with another shape: a view (never a copy)."""
    v = a.view()
    v.shape = shape
    return v


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@functools.cache
def _contact_layout() -> _Layout:
    """The layout of MuJoCo's contact struct, read from the fields of a probe's contacts."""
    mujoco = require_mujoco()
    model = mujoco.MjModel.from_xml_string(_PROBE)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    con = data.contact
    fallback = _Layout(False, 0, 3, 0, 2)
    if data.ncon < 2:
        return fallback
    size = con.pos.strides[0]

    def at(field: np.ndarray) -> int:
        return int(field.ctypes.data - con.pos.ctypes.data)

    geom, address = at(con.geom), at(con.efc_address)
    raw = (
        at(con.frame) == 24
        and geom % 4 == 0
        and address > geom
        and address % 4 == 0
        and con.frame.strides == (size, 8)
        and con.geom.strides == (size, 4)
        and con.efc_address.strides == (size,)
    )
    return (
        _Layout(True, size, (address - geom) // 4 + 1, 0, (address - geom) // 4)
        if raw
        else fallback
    )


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
    front
        Float columns per tick kept in front of the contact record (:attr:`front`, the loop's
        pose and torque): one array :attr:`record_f` holds all of a tick.

    Notes
    -----
    :meth:`record` copies MuJoCo's contact structs raw: two strided views of ``MjData``'s
    contact array (the doubles ``pos`` … ``frame`` and the integers ``geom`` … ``efc_address``
    of every slot), built when the monitor first sees a contact of that ``MjData`` and checked
    against its ``contact`` fields then. MuJoCo keeps the contact array at the start of the
    data's arena (``resetArena`` in ``engine_collision_driver.c``), so the views stay valid for
    the data's life; :meth:`check` says whether they still are. Slots past the tick's contact
    count hold whatever the arena holds there and are masked in :meth:`finish`.
    """

    def __init__(self, scene: MujocoScene, ticks: int = 0, *, front: int = 0) -> None:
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
        self.layout = lay = _contact_layout()
        self.efc_rows = R = 4 * s + 8  # constraint rows kept per tick (raw, as the engine has them)
        # the raw record, one row per tick: [front | count | per slot pos (3), frame (9) | per
        # slot the integers geom (2) … efc_address | efc_force (R) | efc_vel (R)], the contact
        # structs' fields as MuJoCo lays them out (one copy each per tick; integers are exact)
        span = lay.span
        a = front + 1
        b = a + 12 * s
        c = b + span * s
        self.record_f = np.zeros((T, c + 2 * R))
        self.front = self.record_f[:, :front]
        self.count = self.record_f[:, front]
        self.reals = reals = _split(self.record_f[:, a:b], (T, s, 12))
        self.ints = ints = _split(self.record_f[:, b:c], (T, s, span))
        self.pos, self.frame = reals[..., :3], reals[..., 3:]
        self.geom, self.address = ints[..., lay.geom : lay.geom + 2], ints[..., lay.address]
        self.efc_force = self.record_f[:, c : c + R]
        self.efc_vel = self.record_f[:, c + R :]
        self._rows = np.arange(_ROWS)
        self._sticky = np.zeros((T, n, 3)) if scene.contact == "sticky" else None
        self._data: Any = None  # the MjData the raw views read, or None
        self._base = 0  # the address of its contact array
        self._raw = lay.raw  # whether raw views may be tried
        self._none = (
            _frozen(np.zeros((0, 12))),
            _frozen(np.zeros((0, lay.span), dtype=np.int32)),
        )
        self._views = self._none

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
        if data is not self._data and not self.bind(data):
            self._record_fields(data, k, nc)
            return
        if nc > self.slots:
            self._record_some(data, data.contact, k)
            return
        self.count[k] = nc
        reals, ints = self._views
        self.reals[k] = reals  # every slot: the ones past nc are masked in finish
        self.ints[k] = ints
        ne = data.nefc
        if ne <= self.efc_rows:
            self.efc_force[k, :ne] = data.efc_force
            self.efc_vel[k, :ne] = data.efc_vel
        else:  # more constraint rows than the buffer: keep the contacts' rows only
            self._compact_rows(data, k, nc)

    def bind(self, data: Any) -> bool:
        """Build the raw views of ``data``'s contact array when it has contacts, checked against
        its fields; whether :meth:`record` reads ``data`` through them (False: through the
        fields, when it has no contacts yet or MuJoCo's layout is not the one expected).
        """
        if data is self._data:
            return True
        lay = self.layout
        if not self._raw or data.ncon == 0 or data.narena < self.slots * lay.itemsize:
            return False
        con = data.contact
        pos, geom, nc = con.pos, con.geom, data.ncon
        stride = np.lib.stride_tricks.as_strided
        reals = stride(pos, (self.slots, 12), (lay.itemsize, 8), writeable=False)
        ints = stride(geom, (self.slots, lay.span), (lay.itemsize, 4), writeable=False)
        ok = (
            np.array_equal(reals[:nc, :3], pos)
            and np.array_equal(reals[:nc, 3:], con.frame)
            and np.array_equal(ints[:nc, :2], geom)
            and np.array_equal(ints[:nc, lay.address], con.efc_address)
        )
        if not ok:
            self._raw = False  # not MuJoCo's layout: the fields from now on
            return False
        self._data, self._base, self._views = data, pos.ctypes.data, (reals, ints)
        return True

    def raw_views(self, data: Any) -> tuple[FloatArray, np.ndarray]:
        """The raw views (slots, 12) and (slots, span) of ``data``'s contact array
        (:meth:`bind`), or empty arrays when it is not bound.
        """
        return self._views if data is self._data else self._none

    def check(self, data: Any) -> bool:
        """Whether the raw views of ``data`` (if any) still read its contact array."""
        if data is not self._data or data.ncon == 0:
            return True
        return bool(data.contact.pos.ctypes.data == self._base)

    def _record_fields(self, data: Any, k: int, nc: int) -> None:
        """Tick k's contacts through ``data.contact``'s fields (no raw views)."""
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
        else:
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
        adr = self.address[k, :m].astype(np.int64)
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
        live = np.arange(self.slots) < self.count[:, None]  # (T, slots): the tick's contacts
        geom = np.where(live[..., None], self.geom, -1).astype(np.int64)
        address = np.where(live, self.address, -1).astype(np.int64)
        g1, g2 = geom[..., 0], geom[..., 1]
        pad = np.where(g2 == obj, self.lookup[np.maximum(g1, 0)], -1)
        pad = np.where(g1 == obj, self.lookup[np.maximum(g2, 0)], pad)
        valid = (pad >= 0) & (address >= 0) & (g1 >= 0)
        sign = np.where(g2 == obj, 1.0, -1.0)  # the pad is geom 1: the frame's force acts on 2
        F = np.where(live[..., None], self.frame, 0.0).reshape(T, self.slots, 3, 3)
        rows = np.clip(address, 0, self.efc_rows - _ROWS)[..., None] + self._rows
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
        p = np.where(live[..., None], self.pos, 0.0)
        rel = np.einsum("tab,tsa->tsb", rotation, p - position[:, None, :])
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
    backend: str | None = None,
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
    backend
        How each tick copies what it records and reads the next sample: ``"numba"`` (one call
        of :func:`handctrl.sim.mujoco.kernels.copy_tick`), ``"numpy"`` (array operations), or
        ``"auto"`` / None: Numba when the controller's tick is compiled
        (:attr:`HandController.backend`). Both record the same run, to the bit.

    Returns
    -------
    Recording
        The object's pose, the finger forces, cone use, sliding velocity and torque use per
        tick, with the wall time of the loop and of the controller.
    """
    mujoco = require_mujoco()
    compiled = _compiled(backend, controller)
    model, data = scene.model, scene.make_data()
    ticks = round(duration / scene.timestep)
    nv = scene.hand.nv
    qi, vi, ai = scene.qpos_index, scene.qvel_index, scene.actuator_index
    ob = scene.object_body
    monitor = ContactMonitor(scene, ticks, front=7 + nv)
    record = monitor.record
    pose = monitor.front  # per tick [position (3), MuJoCo's quaternion (4), torque (nv)]
    pos, quat, torques = pose[:, :3], pose[:, 3:7], pose[:, 7:]
    wrench, (k0, k1) = (
        (np.zeros(6), (0, 0)) if push is None else (push.wrench, push.ticks(scene.timestep))
    )
    noise = (
        np.random.default_rng(seed).normal(0.0, sensor_noise, size=(ticks, nv))
        if sensor_noise > 0.0
        else None
    )
    pending = np.zeros((latency + 1, nv))  # torques computed, not yet applied (ring buffer)
    step = controller.step
    io = np.zeros(3 * nv)  # [q; dq; τ]: the compiled path's sample and the controller's out
    q, dq, tau = io[:nv], io[nv : 2 * nv], io[2 * nv :]
    quat0 = np.array(data.xquat[ob])
    qpos, qvel, ctrl, xfrc = data.qpos, data.qvel, data.ctrl, data.xfrc_applied
    xpos, xquat = data.xpos[ob], data.xquat[ob]  # views of the object's row: fixed in MjData
    k_step = round(step_time / scene.timestep) if target_step is not None else -1
    stepped = None if target_step is None else controller.targets + target_step
    mj_step = mujoco.mj_step
    clock = time.perf_counter
    t_ctrl = 0.0
    if compiled:
        from handctrl.sim.mujoco.kernels import copy_tick

        monitor.bind(data)
        index = np.concatenate([qi, vi]).astype(np.int64)
        q[:] = qpos[qi] if noise is None or ticks == 0 else qpos[qi] + noise[0]
        dq[:] = qvel[vi]
        noisy = np.zeros((0, nv)) if noise is None else noise
        record_f = monitor.record_f
        reals, ints = monitor.raw_views(data)
        sticky = scene.contact == "sticky"
    wall = clock()
    if compiled:
        for k in range(ticks):
            if push is not None:
                xfrc[ob] = wrench if k0 <= k < k1 else 0.0
            if k == k_step:
                controller.update(targets=stepped)
            t0 = clock()
            step(q, dq, tau)
            t_ctrl += clock() - t0
            if latency:
                pending[k % (latency + 1)] = tau
                ctrl[ai] = pending[(k + 1) % (latency + 1)]  # computed `latency` ticks ago
            else:
                ctrl[ai] = tau
            mj_step(model, data)
            if (
                copy_tick(
                    k,
                    data.ncon,
                    xpos,
                    xquat,
                    qpos,
                    qvel,
                    index,
                    noisy,
                    reals,
                    ints,
                    data.efc_force,
                    data.efc_vel,
                    record_f,
                    io,
                )
                or sticky
            ):  # the contacts are the monitor's (NumPy) this tick
                record(data, k)
                reals, ints = monitor.raw_views(data)
    else:
        for k in range(ticks):
            if push is not None:
                xfrc[ob] = wrench if k0 <= k < k1 else 0.0
            if k == k_step:
                controller.update(targets=stepped)
            q = qpos[qi] if noise is None else qpos[qi] + noise[k]
            t0 = clock()
            step(q, qvel[vi], tau)
            t_ctrl += clock() - t0
            if latency:
                pending[k % (latency + 1)] = tau
                ctrl[ai] = pending[(k + 1) % (latency + 1)]  # computed `latency` ticks ago
            else:
                ctrl[ai] = tau
            torques[k] = tau
            mj_step(model, data)
            pos[k] = xpos
            quat[k] = xquat  # MuJoCo's (w, x, y, z), converted below
            record(data, k)
    wall = clock() - wall
    if not monitor.check(data):
        raise RuntimeError("MuJoCo moved its contact array during the run: the record is void")
    pos, torques = pos.copy(), torques.copy()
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


#: The loop's backends (``backend=`` of :func:`control_loop`).
BACKENDS = ("auto", "numba", "numpy")


def _compiled(backend: str | None, controller: HandController) -> bool:
    """Whether the loop runs :func:`~handctrl.sim.mujoco.kernels.copy_tick`."""
    chosen = as_choice("backend", "auto" if backend is None else backend, BACKENDS)
    if chosen == "numpy":
        return False
    if chosen == "numba":
        if importlib.util.find_spec("numba") is None:
            raise GraspError(
                "backend",
                "Numba installed (pip install 'handctrl[fast]')",
                "not importable",
            )
        return True
    return controller.backend == "numba"
