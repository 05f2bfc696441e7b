r"""The compiled per-tick copies of the MuJoCo loop (Numba, the optional ``fast`` extra).

After each ``mj_step`` the loop of :mod:`.loop` copies what it records (the object's pose, the
torque of the tick, the raw contact structs and constraint rows of :class:`~.loop.ContactMonitor`)
and reads the next tick's sample (the hand's joint angles and velocities, in Pinocchio's order,
plus the sensor noise). In NumPy these are a dozen small array operations per tick, each costing
more than its copy; :func:`copy_tick` does them in one call. It copies only: no arithmetic but the
noise's one addition (``qpos[qi] + noise[k]``, as the NumPy path adds it), so the two paths record
the same bits (tests/sim/mujoco/test_kernels.py). The kernel has an explicit signature (compiled
when this module is imported, cached on disk by Numba): a tick never compiles. The loop imports
this module only when it runs compiled.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types

from handctrl._validation import FloatArray

__all__ = ["copy_tick"]

_VEC = types.Array(types.float64, 1, "C")
_MAT = types.Array(types.float64, 2, "C")
_RAW_F = types.Array(types.float64, 2, "A", readonly=True)  # strided views of mjContact
_RAW_I = types.Array(types.int32, 2, "A", readonly=True)
_SIGNATURE = types.int64(
    types.int64,
    types.int64,
    _VEC,
    _VEC,
    _VEC,
    _VEC,
    types.Array(types.int64, 1, "C"),
    _MAT,
    _RAW_F,
    _RAW_I,
    _VEC,
    _VEC,
    _MAT,
    _VEC,
)


@njit(_SIGNATURE, cache=True)  # not nogil: releasing the GIL costs more than the copies
def copy_tick(  # pragma: no cover  (compiled; its twin in NumPy is the loop's numpy path)
    k: int,
    ncon: int,
    xpos: FloatArray,
    xquat: FloatArray,
    qpos: FloatArray,
    qvel: FloatArray,
    index: np.ndarray,
    noise: FloatArray,
    reals: FloatArray,
    ints: np.ndarray,
    efc_force: FloatArray,
    efc_vel: FloatArray,
    record: FloatArray,
    io: FloatArray,
) -> int:
    """Record tick k and read the sample of tick k + 1.

    Parameters: the tick and MuJoCo's contact count; the object's rows of ``xpos`` (3,) and
    ``xquat`` (4,); ``qpos``, ``qvel`` and the indices [qi; vi] (2nv,) of the hand's joints in
    them; the noise (ticks, nv) added to the angles (no rows: none); the raw views of the
    contact array (slots, 12) (``pos``, ``frame``) and (slots, span) (``geom`` …
    ``efc_address``) (no rows: not bound); ``efc_force`` and ``efc_vel`` (nefc,); the record
    (ticks, 7 + nv + 1 + (12 + span) slots + 2 rows) = [pos, quat, τ, count, contacts' reals,
    their integers, efc_force, efc_vel] (:class:`~handctrl.sim.mujoco.ContactMonitor`); the
    controller's buffer (3nv,) [q; dq; τ]: τ is read, q and dq (the next tick's) written.

    Returns 0, or 1 when the contacts are the NumPy path's (more than the slots or the rows,
    or no raw views): the kernel has then recorded all but them.
    """
    nv = io.shape[0] // 3
    row = record[k]
    for a in range(3):
        row[a] = xpos[a]
    for a in range(4):
        row[3 + a] = xquat[a]
    for a in range(nv):
        row[7 + a] = io[2 * nv + a]
    for a in range(nv):
        io[nv + a] = qvel[index[nv + a]]
    if k + 1 < noise.shape[0]:
        for a in range(nv):
            io[a] = qpos[index[a]] + noise[k + 1, a]
    else:
        for a in range(nv):
            io[a] = qpos[index[a]]
    if ncon == 0:
        return 0
    slots, span = ints.shape
    nefc = efc_force.shape[0]
    count = 7 + nv
    first = count + 1 + (12 + span) * slots  # efc_force's column
    rows = (record.shape[1] - first) // 2
    if ncon > slots or nefc > rows or reals.shape[0] != slots:
        return 1
    row[count] = ncon
    for s in range(ncon):
        for a in range(12):
            row[count + 1 + 12 * s + a] = reals[s, a]
        for a in range(span):
            row[count + 1 + 12 * slots + span * s + a] = ints[s, a]
    for r in range(nefc):
        row[first + r] = efc_force[r]
        row[first + rows + r] = efc_vel[r]
    return 0
