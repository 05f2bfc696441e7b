"""Input checks shared by every public function: one helper per kind of argument.

Every check raises :class:`~handctrl.errors.GraspError` naming the argument, what was expected and
what was received. Nothing is silently normalised or converted: numbers must be real numbers
(not strings, booleans or complex), arrays rectangular, values finite and within
:data:`MAGNITUDE`, booleans real booleans, integers real integers.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handctrl.errors import GraspError

__all__ = [
    "MAGNITUDE",
    "UNIT_TOL",
    "FloatArray",
    "as_bool",
    "as_choice",
    "as_direction",
    "as_float_array",
    "as_gains",
    "as_int",
    "as_per_contact",
    "as_real_array",
    "as_scalar",
    "as_transform",
    "as_unit_vectors",
    "as_vector3",
    "as_vectors",
    "as_wrench",
    "describe",
    "known_options",
    "read_only",
    "same_shape",
]

#: Relative tolerance on the norm of a unit vector: | |n| - 1 | <= UNIT_TOL.
UNIT_TOL = 1e-6
#: Largest accepted magnitude of any physical input (m, N, kg, N/m …): beyond it, products of a
#: few such numbers leave float64's range or lose every digit, so no answer would be right.
MAGNITUDE = 1e12
#: Tolerance of a rotation matrix: |RᵀR − I| and |det R − 1|.
ROTATION_TOL = 1e-6

FloatArray = NDArray[np.float64]


def describe(value: Any) -> str:
    """A short description of ``value`` for an error message (never the whole array)."""
    if isinstance(value, np.ndarray):
        return f"array of shape {value.shape} ({value.dtype})"
    if isinstance(value, (list, tuple)) and len(value) > 6:
        return f"{type(value).__name__} of {len(value)} items"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def read_only(value: Any) -> FloatArray:
    """A read-only float64 copy of ``value`` (the arrays held by frozen results)."""
    arr = np.array(value, dtype=np.float64)
    arr.setflags(write=False)
    return arr


def as_real_array(name: str, value: Any) -> np.ndarray:
    """``value`` as an array of real numbers (ints or floats; not yet checked finite), or a
    GraspError: never booleans, complex numbers, strings, objects or ragged nested lists.
    """
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:  # e.g. ragged nested lists
        raise GraspError(
            name,
            "an array of numbers",
            describe(value),
            detail=f"expected an array of numbers ({exc})",
        ) from None
    if arr.dtype.kind not in "iuf":
        kind = {
            "b": "booleans",
            "c": "complex numbers",
            "U": "strings",
            "S": "bytes",
            "O": "objects or a ragged nested list",
        }.get(arr.dtype.kind, f"dtype {arr.dtype}")
        raise GraspError(name, "real numbers", f"{kind}: {describe(value)}")
    return arr


def as_float_array(name: str, value: Any, *, ndim: int | None = None) -> FloatArray:
    """``value`` as a finite float64 array of real numbers within ±:data:`MAGNITUDE`."""
    arr = np.asarray(as_real_array(name, value), dtype=np.float64)
    if ndim is not None and arr.ndim != ndim:
        raise GraspError(name, f"a {ndim}-D array", f"shape {arr.shape}")
    if arr.size == 0 or np.abs(arr).max() <= MAGNITUDE:  # one reduction: False for NaN and inf
        return arr
    finite = np.isfinite(arr)
    if not np.all(finite):
        bad = tuple(int(i) for i in np.argwhere(~finite)[0])
        where = f" at index {bad}" if bad else ""
        raise GraspError(name, "finite values", f"{arr[bad]}{where}")
    big = np.abs(arr) > MAGNITUDE
    if np.any(big):
        bad = tuple(int(i) for i in np.argwhere(big)[0])
        where = f" at index {bad}" if bad else ""
        raise GraspError(name, f"values within ±{MAGNITUDE:g}", f"{arr[bad]:g}{where}")
    return arr


def as_vectors(
    name: str,
    value: Any,
    *,
    batch: bool = False,
    min_rows: int = 1,
    rows: int | None = None,
    per: str = "row",
) -> FloatArray:
    """An ``(n, 3)`` array (or ``(B, n, 3)`` when ``batch``) of finite 3-vectors; with ``rows``
    exactly that many (the message says "one ``per`` ...", e.g. per="contact per finger").
    """
    arr = as_float_array(name, value)
    if rows is not None and not batch and arr.shape != (rows, 3):
        raise GraspError(name, f"shape ({rows}, 3), one {per}", f"shape {arr.shape}")
    want = 3 if batch else 2
    if arr.ndim != want or arr.shape[-1] != 3 or arr.shape[-2] < min_rows:
        expected = "(B, n, 3)" if batch else "(n, 3)"
        raise GraspError(name, f"shape {expected} with n >= {min_rows}", f"shape {arr.shape}")
    return arr


def as_vector3(name: str, value: Any) -> FloatArray:
    """A finite 3-vector."""
    arr = as_float_array(name, value)
    if arr.shape != (3,):
        raise GraspError(name, "shape (3,)", f"shape {arr.shape}")
    return arr


def as_direction(name: str, value: Any) -> FloatArray:
    """A direction: a non-zero finite 3-vector, returned normalised to unit length."""
    arr = as_vector3(name, value)
    norm = float(np.linalg.norm(arr))
    if norm == 0.0:
        raise GraspError(name, "a non-zero 3-vector", "the zero vector")
    out: FloatArray = arr / norm
    return out


def as_wrench(name: str, value: Any) -> FloatArray:
    """A finite wrench (6,) = [force (3) [N], moment (3) [N·m]]."""
    arr = as_float_array(name, value)
    if arr.shape != (6,):
        raise GraspError(name, "shape (6,) = [force, moment]", f"shape {arr.shape}")
    return arr


def same_shape(name_a: str, a: FloatArray, name_b: str, b: FloatArray) -> None:
    """Both arrays have the same shape."""
    if a.shape != b.shape:
        raise GraspError(name_b, f"the shape of {name_a} {a.shape}", f"shape {b.shape}")


def as_unit_vectors(name: str, value: Any, *, tol: float = UNIT_TOL) -> FloatArray:
    """An ``(n, 3)`` array of unit vectors: | |n_i| - 1 | <= ``tol`` (not normalised)."""
    arr = as_vectors(name, value)
    norms = np.linalg.norm(arr, axis=-1)
    bad = np.flatnonzero(np.abs(norms - 1.0) > tol)
    if bad.size:
        i = int(bad[0])
        raise GraspError(
            name, f"unit vectors (| |n| - 1 | <= {tol:g})", f"norm {norms[i]:.6g} at row {i}"
        )
    return arr


def as_per_contact(
    name: str,
    value: Any,
    n: int,
    *,
    minimum: float | None = 0.0,
    strict: bool = False,
    allow_inf: bool = False,
) -> FloatArray:
    """A scalar or ``(n,)`` array broadcast to ``(n,)``; values ``>= minimum`` (``>`` if strict);
    ``allow_inf`` accepts +inf (no bound).
    """
    arr = np.asarray(as_real_array(name, value), dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise GraspError(name, f"a scalar or shape ({n},)", f"shape {arr.shape}")
    finite = np.isfinite(arr) | (allow_inf & (arr == np.inf))
    if not np.all(finite):
        raise GraspError(name, "finite values", f"{arr[~finite][0]}")
    if np.any(np.isfinite(arr) & (np.abs(arr) > MAGNITUDE)):
        raise GraspError(name, f"values within ±{MAGNITUDE:g}", f"{np.abs(arr).max():g}")
    if minimum is not None:
        bad = arr <= minimum if strict else arr < minimum
        if np.any(bad):
            op = ">" if strict else ">="
            raise GraspError(name, f"values {op} {minimum:g}", f"{arr[bad][0]:g}")
    return arr


def as_scalar(
    name: str,
    value: Any,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    strict: bool = False,
    allow_inf: bool = False,
) -> float:
    """A finite real number (``>= minimum``, or ``>`` if strict; ``<= maximum``)."""
    if type(value) is float or (type(value) is int and abs(value) <= 2**53):  # without numpy
        x = float(value)
    else:
        arr = as_real_array(name, value)
        if arr.ndim != 0:
            raise GraspError(name, "a number", describe(value))
        x = float(arr)
    if not (math.isfinite(x) or (allow_inf and x == math.inf)):
        raise GraspError(name, "a finite number", str(x))
    if math.isfinite(x) and abs(x) > MAGNITUDE:
        raise GraspError(name, f"a number within ±{MAGNITUDE:g}", f"{x:g}")
    if minimum is not None and (x <= minimum if strict else x < minimum):
        op = ">" if strict else ">="
        raise GraspError(name, f"a number {op} {minimum:g}", f"{x:g}")
    if maximum is not None and x > maximum:
        raise GraspError(name, f"a number <= {maximum:g}", f"{x:g}")
    return x


def as_int(name: str, value: Any, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """An integer (a Python or numpy int, not a bool, not a float such as 1.5 or 2.0)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise GraspError(name, "an integer", describe(value))
    k = int(value)
    if minimum is not None and k < minimum:
        raise GraspError(name, f"an integer >= {minimum}", str(k))
    if maximum is not None and k > maximum:
        raise GraspError(name, f"an integer <= {maximum}", str(k))
    return k


def as_bool(name: str, value: Any) -> bool:
    """A boolean (True/False, or numpy's): not a string such as ``"no"``, not a number."""
    if not isinstance(value, (bool, np.bool_)):
        raise GraspError(name, "True or False", describe(value))
    return bool(value)


def as_choice(name: str, value: Any, choices: Collection[str]) -> str:
    """One of ``choices`` (strings)."""
    if not isinstance(value, str) or value not in choices:
        listed = ", ".join(repr(c) for c in choices)
        raise GraspError(name, f"one of {listed}", describe(value))
    return value


def known_options(changes: dict[str, Any], fields: Collection[str], what: str) -> dict[str, Any]:
    """``changes`` (keyword overrides of an options object) when every name is one of
    ``fields``; else a GraspError naming the first unknown one and listing ``fields``
    (``what``: e.g. "a planner option").
    """
    unknown = sorted(set(changes) - set(fields))
    if unknown:
        raise GraspError(unknown[0], f"{what}: one of {', '.join(fields)}", f"{unknown[0]!r}")
    return changes


def as_transform(name: str, value: Any) -> FloatArray:
    """A rigid transform as a (4, 4) homogeneous matrix: an object with ``.homogeneous`` (e.g.
    ``pinocchio.SE3``), a (4, 4) matrix (rotation with RᵀR = I, det R = +1, last row
    [0, 0, 0, 1]), or a (3,) translation (no rotation).
    """
    homogeneous = getattr(value, "homogeneous", None)
    arr = as_float_array(name, value if homogeneous is None else homogeneous)
    if arr.shape == (3,):
        out = np.eye(4)
        out[:3, 3] = arr
        return out
    if arr.shape != (4, 4):
        raise GraspError(
            name, "a (4, 4) homogeneous matrix, a (3,) translation or an SE3", f"shape {arr.shape}"
        )
    R = arr[:3, :3]
    ortho = float(np.max(np.abs(R.T @ R - np.eye(3))))
    last = float(np.max(np.abs(arr[3] - [0.0, 0.0, 0.0, 1.0])))
    if ortho > ROTATION_TOL or last > ROTATION_TOL or np.linalg.det(R) < 0.0:
        raise GraspError(
            name,
            "a rigid transform (RᵀR = I, det R = +1, last row [0, 0, 0, 1])",
            f"|RᵀR − I| = {ortho:.3g}, det R = {np.linalg.det(R):.3g}, last row {arr[3].tolist()}",
        )
    return np.array(arr)


def as_gains(
    name: str, value: Any, n: int, *, strict: bool = False, matrix: bool | None = None
) -> FloatArray:
    """Per-contact gains or stiffnesses: (n,) scalars or (n, 3, 3) symmetric PSD matrices.

    Accepts a scalar or (n,) (returned as (n,)), a shared (3, 3) or (n, 3, 3) matrices (returned
    as (n, 3, 3)). Scalars must be >= 0 (> 0 with ``strict``). ``matrix=True`` returns (n, 3, 3)
    always (scalars times I), ``matrix=False`` refuses matrices.
    """
    arr = as_float_array(name, value)
    if arr.ndim <= 1:
        k = as_per_contact(name, arr, n, minimum=0.0, strict=strict)
        return k[:, None, None] * np.eye(3) if matrix else k
    if matrix is False:
        raise GraspError(name, f"a scalar or ({n},)", f"shape {arr.shape}")
    if arr.shape == (3, 3):
        arr = np.broadcast_to(arr, (n, 3, 3))
    if arr.shape != (n, 3, 3):
        raise GraspError(name, f"a scalar, ({n},), (3, 3) or ({n}, 3, 3)", f"shape {arr.shape}")
    scale = 1.0 + float(np.abs(arr).max())
    if not np.allclose(arr, np.swapaxes(arr, 1, 2), atol=1e-9 * scale):
        raise GraspError(name, "symmetric (3, 3) matrices", "a non-symmetric matrix")
    lam = np.linalg.eigvalsh(arr)
    floor = lam[:, 0].min()
    if floor < -1e-9 * scale or (strict and floor <= 1e-12 * scale):
        what = "positive definite" if strict else "positive semi-definite"
        raise GraspError(name, f"{what} (3, 3) matrices", f"least eigenvalue {floor:.3g}")
    return np.array(arr)
