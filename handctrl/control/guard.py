r"""The sample guard of a control loop: what enters a tick and what leaves it.

A sample (q, dq) is copied into the guard's buffer, clamped to ±1e10 on the way in so that the
law's products never overflow or meet an inf (no floating-point warning on a bad sample). After the
law has written its torque, one product checks everything at once: with
:math:`s = a \circ [q; dq] + b` scaled so that :math:`|s| \le 1` exactly when q is within the joint
limits (± ``q_margin``) and |dq| within ``dq_max``,

.. math:: \max\big(s, \tau/\tau_{max}, -s, -\tau/\tau_{max}\big) \le 1

(NaN fails it too). A failing check is diagnosed: a non-finite or out-of-range sample, or a
non-finite torque, **rejects** the tick (the last safe command is returned and the reason kept);
a torque beyond the limits is **saturated** (counted) and accepted. Nothing here raises on a
sample, nothing logs, and a tick allocates only the command it returns.

What a sample may be: q and dq are arrays (or array-likes) of **real** numbers of shape (nv,):
float64 arrays take the fast path; other integer or floating dtypes and lists are converted. A
complex sample (even with zero imaginary parts), booleans, strings, bytes, objects, a ragged list
or anything whose conversion raises rejects the tick, naming ``q`` or ``dq`` — never a
``ComplexWarning``, never a silent conversion.

What ``out`` may be: None (a new array is returned) or a writeable float64 ndarray of shape
(nv,). It is validated once when a new array is bound (the guard remembers the last valid one, so
a loop that reuses its buffer pays one identity test per tick); anything else — a wrong shape, a
read-only, integer, float32 or complex array, a list — rejects the tick (reason ``out: …``), is
never written, and the last safe command comes back as a new array. ``out`` is never truncated.

Joint order: with ``order`` (``Hand.joint_order``: ``order[k]`` is the model index of the
driver's k-th joint) the guard reads q and dq in the driver's order, hands the law the model's
order (:math:`q_{model}[order] = q_{driver}`) and returns :math:`\tau_{model}[order]`; the
reasons name the driver's index and the joint.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray

__all__ = ["SampleGuard", "StepInfo"]

#: Samples are clamped to ±_HUGE on the way in (then rejected by the range check).
_HUGE = 1e10
_max = np.maximum.reduce
_F8 = np.dtype(np.float64)
#: dtype kinds a sample may have (signed, unsigned integers and floating point).
_REAL_KINDS = "iuf"
_KIND_NAMES = {
    "b": "booleans",
    "c": "complex numbers",
    "U": "strings",
    "S": "bytes",
    "O": "objects (or a ragged list)",
}


@dataclass(frozen=True)
class StepInfo:
    """Counters and the last tick's verdict of a :class:`~handctrl.control.HandController`."""

    ticks: int  #: ticks run
    fault: bool  #: the last tick rejected its sample (and returned the last safe command)
    fault_reason: str | None  #: why (None if it did not)
    fault_count: int  #: ticks with a fault
    saturated: int  #: joints saturated by the last tick
    saturation_count: int  #: ticks that saturated a joint
    mode: str  #: "cartesian" or "joint"


class SampleGuard:
    r"""Range and finiteness checks, torque saturation, fault bookkeeping and the last safe command
    of a control loop (module docstring).

    Parameters
    ----------
    lower, upper
        Accepted range of q (nv,) [rad] (the joint limits widened by the margin; ±inf: none).
    dq_max
        Largest accepted |dq| (nv,) [rad/s] (inf: none).
    torque_limits
        |τ| limits (nv,) [N·m] (inf: none).
    safe_command
        The command (nv,) [N·m] returned by a rejected tick before the first accepted one.
    order
        The driver's joint order (nv,) (``Hand.joint_order``), or None: samples and commands
        in the model's order. The other arguments are in the model's order.
    joint_names
        The model's joint names (nv,), for the reasons; default ``joint k``.

    Attributes
    ----------
    sample
        The buffer [q; dq; 1] (2nv + 1,) a law reads (filled by :meth:`run`).
    tau
        The buffer (nv,) a law writes its torque into (one of two slots: :meth:`run` hands the
        current one to the law).
    """

    __slots__ = (
        "_check",
        "_dq",
        "_minus_huge",
        "_names",
        "_order",
        "_out",
        "_perm",
        "_plus_huge",
        "_q",
        "_range_rows",
        "_rows",
        "_safe",
        "_safe_rows",
        "_safe_view",
        "_shape",
        "_view",
        "fault",
        "fault_count",
        "fault_reason",
        "limits",
        "range_offset",
        "range_scale",
        "sample",
        "saturated",
        "saturation_count",
        "tau",
        "ticks",
    )

    def __init__(
        self,
        lower: FloatArray,
        upper: FloatArray,
        dq_max: FloatArray,
        torque_limits: FloatArray,
        safe_command: FloatArray,
        *,
        order: Any = None,
        joint_names: Any = None,
    ) -> None:
        nv = len(lower)
        self._shape = (nv,)
        self._names = (
            tuple(f"joint {k}" for k in range(nv)) if joint_names is None else tuple(joint_names)
        )
        self._order = self._perm = None
        if order is not None:
            self._order = np.array(order, dtype=np.intp)
            self._perm = np.argsort(self._order)  # model → driver index: q_model = q[perm]
        # u = [τ_b; q; dq; 1; τ_a]: two command slots around the sample, the one a law writes
        # (tau) and the last safe one, swapped when a command is accepted (no copy). The check of
        # slot a reads the view [q; dq; 1; τ_a], of slot b the view [τ_b; q; dq; 1].
        u = np.zeros(4 * nv + 1)
        u[3 * nv] = 1.0
        self.sample = u[nv : 3 * nv + 1]
        self._q, self._dq = u[nv : 2 * nv], u[2 * nv : 3 * nv]
        self.tau, self._safe = u[3 * nv + 1 :], u[:nv]
        self._view, self._safe_view = u[nv:], u[: 3 * nv + 1]
        self._plus_huge, self._minus_huge = np.full(nv, _HUGE), np.full(2 * nv + 1, -_HUGE)
        self.limits = np.array(torque_limits, dtype=np.float64)
        self.range_scale, self.range_offset = self._range(lower, upper, dq_max)
        rows = self._check_rows(self.range_scale, self.range_offset, self.limits)
        self._rows = rows  # for [sample; τ]
        self._range_rows = rows[: 2 * nv, : 2 * nv + 1]  # s of the sample alone
        self._safe_rows = np.hstack([rows[:, 2 * nv + 1 :], rows[:, : 2 * nv + 1]])  # [τ; sample]
        self._check = np.zeros(len(rows))
        self._safe[:] = np.clip(safe_command, -self.limits, self.limits)
        self.ticks = self.fault_count = self.saturated = self.saturation_count = 0
        self.fault = False
        self.fault_reason: str | None = None
        self._out: FloatArray | None = None  # the last ``out`` found valid

    @staticmethod
    def _range(
        lower: FloatArray, upper: FloatArray, dq_max: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """(a, b) (2nv,) with s = a ∘ [q; dq] + b in [−1, 1] exactly on the accepted range."""
        # an infinite bound is the clamp ±1e10 (a one-sided range is still checked on its side)
        lo = np.maximum(np.concatenate([lower, -dq_max]), -_HUGE)
        hi = np.minimum(np.concatenate([upper, dq_max]), _HUGE)
        half = np.maximum(0.5 * (hi - lo), 1e-12)
        return 1.0 / half, -0.5 * (hi + lo) / half

    @staticmethod
    def _check_rows(a: FloatArray, b: FloatArray, limits: FloatArray) -> FloatArray:
        """The rows (6nv, 3nv + 1) mapping [q; dq; 1; τ] to [s; τ/τ_max; −s; −τ/τ_max]."""
        nv = len(limits)
        rows = np.zeros((6 * nv, 3 * nv + 1))
        rows[: 2 * nv, : 2 * nv], rows[: 2 * nv, 2 * nv] = np.diag(a), b
        rows[2 * nv : 3 * nv, 2 * nv + 1 :] = np.diag(
            np.where(np.isfinite(limits), 1.0 / limits, 0.0)
        )
        rows[3 * nv :] = -rows[: 3 * nv]
        return rows

    # -- the tick -----------------------------------------------------------------------------
    def run(
        self, q: Any, dq: Any, out: FloatArray | None, law: Callable[[FloatArray], Any]
    ) -> FloatArray:
        """One guarded tick: copy the sample into :attr:`sample` (clamped), let ``law(tau)``
        write the torque into :attr:`tau`, check both at once (module docstring) and return the
        command, saturated if need be, or the last safe one; written to ``out`` when given.
        Never raises on a bad sample or a bad ``out`` (module docstring).
        """
        self.ticks += 1
        if out is not None and (out is not self._out or out.dtype is not _F8):
            reason = self._bind_out(out)
            if reason is not None:
                return self.reject(reason, None)
        try:
            if (
                q.dtype is not _F8
                or dq.dtype is not _F8
                or q.shape != self._shape
                or dq.shape != self._shape
            ):
                raise ValueError
            if self._perm is None:
                np.minimum(q, self._plus_huge, out=self._q)
                np.minimum(dq, self._plus_huge, out=self._dq)
            else:
                np.take(q, self._perm, out=self._q)
                np.take(dq, self._perm, out=self._dq)
                np.minimum(self._q, self._plus_huge, out=self._q)
                np.minimum(self._dq, self._plus_huge, out=self._dq)
        except (AttributeError, ValueError, TypeError):
            loaded = self._load_slow(q, dq)
            if isinstance(loaded, str):
                return self.reject(loaded, out)
            q, dq = loaded
        np.maximum(self.sample, self._minus_huge, out=self.sample)  # NaN passes, caught below
        tau = self.tau
        law(tau)
        check = self._check
        np.dot(self._rows, self._view, out=check)
        if not _max(check) <= 1.0:  # also catches NaN
            reason = self._diagnose(q, dq)
            if reason is not None:
                return self.reject(reason, out)
        else:
            self.saturated = 0
        return self._accept(out)

    def accept(self, saturated: int, out: FloatArray | None) -> FloatArray:
        """Record an accepted tick whose command a compiled law wrote into :attr:`tau` (already
        checked and clipped: ``saturated`` joints); the command, as :meth:`run` returns it.
        ``out`` must be None or the buffer bound by an earlier :meth:`run`.
        """
        self.ticks += 1
        self.saturated = saturated
        if saturated:
            self.saturation_count += 1
        return self._accept(out)

    def _accept(self, out: FloatArray | None) -> FloatArray:
        """The accepted command in :attr:`tau` becomes the last safe one; returned or written."""
        if self.fault:
            self.fault, self.fault_reason = False, None
        tau = self.tau
        # the new safe command; the law writes the other slot next tick
        self.tau, self._safe = self._safe, tau
        self._view, self._safe_view = self._safe_view, self._view
        self._rows, self._safe_rows = self._safe_rows, self._rows
        if out is None:
            return tau.copy() if self._order is None else tau[self._order]
        try:
            if self._order is None:
                out[...] = tau
            else:
                np.take(tau, self._order, out=out)
        except (ValueError, TypeError):  # made read-only or reshaped since it was bound
            self._out = None
            return self.reject(f"out: {self._out_problem(out)}", None)
        return out

    @property
    def perm(self) -> Any:
        """The model → driver index map (q_model = q_driver[perm]), or None."""
        return self._perm

    def out_is_bound(self, out: Any) -> bool:
        """Whether ``out`` is None or the buffer already validated (no check needed)."""
        bound = self._out
        return out is None or (bound is not None and out is bound and bound.dtype is _F8)

    def reject(self, reason: str, out: FloatArray | None) -> FloatArray:
        """Record a rejected tick; the last safe command (written to ``out`` when given)."""
        self.fault_reason = reason
        self.fault = True
        self.fault_count += 1
        self.saturated = 0
        if out is not None:
            try:
                out[...] = self.last_command
                return out
            except (ValueError, TypeError):  # made read-only or reshaped since it was bound
                self._out = None
        return self.last_command

    def _out_problem(self, out: Any) -> str | None:
        """Why ``out`` cannot receive the command, or None."""
        expected = f"expected a writeable float64 array of shape {self._shape}"
        if not isinstance(out, np.ndarray):
            return f"{expected}, got {type(out).__name__}"
        if out.dtype != _F8 or out.shape != self._shape:
            return f"{expected}, got {out.dtype} of shape {out.shape}"
        if not out.flags.writeable:
            return f"{expected}, got a read-only array"
        return None

    def _bind_out(self, out: Any) -> str | None:
        """Validate a new ``out`` (remembered when valid); the rejection reason, or None."""
        problem = self._out_problem(out)
        if problem is not None:
            self._out = None
            return f"out: {problem}"
        self._out = out
        return None

    def _load_slow(self, q: Any, dq: Any) -> tuple[FloatArray, FloatArray] | str:
        """Accept arrays of real numbers of the right shape (converted to float64, returned);
        otherwise the reason to reject the sample. Never raises, whatever the sample is.
        """
        arrays = []
        for name, value, buf in (("q", q, self._q), ("dq", dq, self._dq)):
            try:
                raw = np.asarray(value)
                kind = raw.dtype.kind
                arr = np.asarray(raw, dtype=np.float64) if kind in _REAL_KINDS else None
            except Exception:  # a sample from a driver: any failure is a fault, not a crash
                return f"{name}: not an array of real numbers"
            if arr is None:
                what = _KIND_NAMES.get(kind, f"dtype {raw.dtype}")
                return f"{name}: expected real numbers, got {what}"
            if arr.shape != self._shape:
                return f"{name}: expected shape {self._shape}, got {arr.shape}"
            np.minimum(arr if self._perm is None else arr[self._perm], self._plus_huge, out=buf)
            arrays.append(arr)
        return arrays[0], arrays[1]

    def _diagnose(self, q: FloatArray, dq: FloatArray) -> str | None:
        """After a check failure: the rejection reason, or None after saturating τ in place
        (``q``, ``dq``: the sample as float64 arrays, before clamping).
        """
        nv = self._shape[0]
        s = np.abs(self._range_rows @ self.sample)  # |s|, apart from τ
        for name, raw in (("q", q), ("dq", dq)):
            if not np.all(np.isfinite(raw)):
                k = int(np.flatnonzero(~np.isfinite(raw))[0])  # the sample's own index
                joint = self._names[k if self._order is None else int(self._order[k])]
                return f"{name}[{k}] is not finite ({joint})"
        if not np.all(s <= 1.0):
            k = int(np.argmax(s))
            j = k % nv  # the model's index
            at, joint = j if self._perm is None else int(self._perm[j]), self._names[j]
            if k < nv:
                return (
                    f"q[{at}] = {self.sample[k]:.4g} rad is outside the joint limits (+ margin) "
                    f"({joint})"
                )
            return f"dq[{at}] = {self.sample[k]:.4g} rad/s exceeds dq_max ({joint})"
        tau = self.tau
        if not np.all(np.isfinite(tau)):
            return "the torque is not finite"
        over = np.abs(tau) > self.limits
        self.saturated = int(np.count_nonzero(over))
        if self.saturated:
            self.saturation_count += 1
            np.clip(tau, -self.limits, self.limits, out=tau)
        return None

    # -- introspection ------------------------------------------------------------------------
    @property
    def last_command(self) -> FloatArray:
        """The last safe command (nv,) [N·m] (a copy), in the driver's order if one is set."""
        return self._safe.copy() if self._order is None else self._safe[self._order]

    def status(self, mode: str) -> StepInfo:
        """The counters and the last tick's verdict, for a controller in ``mode``."""
        return StepInfo(
            self.ticks,
            self.fault,
            self.fault_reason,
            self.fault_count,
            self.saturated,
            self.saturation_count,
            mode,
        )
