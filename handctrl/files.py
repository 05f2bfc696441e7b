r"""Results as files: one versioned format for plans, gain windows and controller settings, written
as JSON for people (``.json``) or as arrays beside a JSON header (``.npz``).

A file holds one **document**:

.. code-block:: text

    {
      "format": "handctrl",              always
      "kind": "GraspPlan",               what it holds: a key of KINDS
      "schema_version": 1,               SCHEMA_VERSION; a newer file is refused with a reason
      "handctrl_version": "0.1.0",       the writer (informative)
      "frame": "object",                 the frame every point, normal, force and wrench is in
      "frames": {"object": "..."},       that frame in words (FRAMES)
      "units": "SI: ...",                UNITS
      "non_finite": "...",               how inf and nan are written (NON_FINITE)
      "derived": {"gains.kv": 1.46},     computed properties, for readers (re-checked on load)
      "digest": "sha256:...",            of everything else: an edited file is refused
      "data": {...}                      the object's fields, nested results as objects
    }

Values: numbers are JSON numbers (Python writes the shortest decimal that reads back as the same
float64, so a saved array loads bit for bit); the non-finite numbers are the strings ``"inf"``,
``"-inf"`` and ``"nan"`` (:func:`json_ready`, also the convention of ``handctrl … --json``);
arrays are nested lists (an empty one ``{"empty": <shape>}``), or in an ``.npz`` file
``{"npz": "<name>"}`` naming the array stored beside the header (named by its field path, e.g.
``force_plan.forces``); a result or array already
written at an earlier path is ``{"ref": "<path>"}`` (the Grasp that a plan, its force plan and its
gain window share is written once, and loads as one object).

Loading (:func:`load`, and ``ForcePlan.load``, ``GainBounds.load``, ``GraspPlan.load``,
:meth:`ControllerSettings.load`) checks the envelope (format, kind, schema version, frame) and the
digest, rebuilds every object through its constructor from the field types (a
:class:`~handctrl.Grasp` re-validates its points, unit normals and friction), and re-checks it:
an object with a ``check()`` (a :class:`~handctrl.ForcePlan`) must pass it unless its own status
is ``"infeasible"``, an object with a ``recomputed()`` (a :class:`~handctrl.GainBounds`: the
window re-computed from its grasp, forces and disturbance) must agree with it within
:data:`DERIVED_RTOL`, and every derived value must agree with the loaded object's. Any problem is
one :class:`~handctrl.errors.ConfigError` naming the file and the field. A file edited by hand
keeps its digest and is refused; remove its ``digest`` entry to load it anyway (re-validated and
re-checked).

Frames: a plan (:class:`~handctrl.ForcePlan`, :class:`~handctrl.GainBounds`,
:class:`~handctrl.GraspPlan`) is in the **object frame** (origin at the centre of mass O); a
:class:`ControllerSettings` — what a :class:`~handctrl.HandController` is built from — is in the
**palm frame** (the hand model's root frame).

May import: ``errors`` and ``_validation`` (it is at the base of the chain: the planning, gains
and control stages save their results through it).
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import math
import os
import tempfile
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, NamedTuple, TypeVar, Union

import numpy as np

from handctrl._validation import (
    FloatArray,
    as_choice,
    as_float_array,
    as_gains,
    as_scalar,
    as_transform,
    as_vectors,
    describe,
    read_only,
    same_shape,
)
from handctrl.errors import ConfigError, GraspError

__all__ = [
    "FORMAT",
    "FRAMES",
    "KINDS",
    "NON_FINITE",
    "SCHEMA_VERSION",
    "SUFFIXES",
    "UNITS",
    "ControllerSettings",
    "Document",
    "from_dict",
    "json_ready",
    "load",
    "pretty_json",
    "read",
    "save",
    "to_dict",
]

#: The ``format`` entry of every document.
FORMAT = "handctrl"
#: The version of the layout of ``data`` this handctrl writes and reads.
SCHEMA_VERSION = 1
#: The file name endings :func:`save` and :func:`read` know.
SUFFIXES = (".json", ".npz")
#: The frames a document's vectors may be in, in words.
FRAMES = {
    "object": "origin at the object's centre of mass O, axes fixed in the object: contact points "
    "ρ_i [m] from O, inward unit normals, forces f_i [N] applied by the fingers on the object, "
    "the external wrench [N, N·m] about O",
    "palm": "the hand model's root frame: fingertip targets [m], forces [N] applied by the "
    "fingers on the object, fingertip stiffness [N/m] and damping [N·s/m], object pose "
    "p_palm = R p_object + t",
}
#: The kinds of documents: their frame and what they hold.
KINDS = {
    "ForcePlan": ("object", "contact forces for a grasp and their certificate"),
    "GainBounds": ("object", "the finger-gain window of a grasp and the selected gains"),
    "GraspPlan": ("object", "forces, certificate, gains and status of a grasp"),
    "ControllerSettings": ("palm", "what a HandController is built from"),
}
#: The units of every document.
UNITS = (
    "SI: m, N, rad, kg, s; finger stiffness N/m and damping N·s/m, object stiffness N·m/rad, "
    "posture gains N·m/rad and N·m·s/rad"
)
#: How non-finite numbers are written (JSON has no inf and nan).
NON_FINITE = 'the strings "inf", "-inf" and "nan" stand for the IEEE-754 values'
#: Computed properties written beside the data for readers, re-checked on load (by kind).
DERIVED = {"GainBounds": ("kv", "damping_ratio", "max_disturbance")}
#: Relative agreement asked of a derived value re-computed on load.
DERIVED_RTOL = 1e-9

T = TypeVar("T")


# -- numbers -----------------------------------------------------------------------------------
def _number(x: float) -> float | str:
    """A float as JSON: itself if finite, else ``"inf"``, ``"-inf"`` or ``"nan"``."""
    if math.isfinite(x):
        return x
    return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")


def json_ready(value: Any) -> Any:
    """``value`` with every number JSON can write: numpy arrays and scalars as lists and Python
    numbers, tuples as lists, paths as strings, and inf/-inf/nan as the strings ``"inf"``,
    ``"-inf"``, ``"nan"`` (:data:`NON_FINITE`), recursively; mappings keep their keys.
    """
    if isinstance(value, Mapping):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return json_ready(value.tolist())
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return _number(float(value))
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return value


# -- the document ------------------------------------------------------------------------------
class Document(NamedTuple):
    """A file read and checked by :func:`read` (its envelope and digest), not yet rebuilt."""

    kind: str  #: a key of :data:`KINDS`
    schema_version: int
    frame: str  #: a key of :data:`FRAMES`
    data: dict[str, Any]  #: the fields, as written (arrays as lists or ``{"npz": name}``)
    derived: dict[str, Any]
    arrays: dict[str, np.ndarray]  #: the arrays of an ``.npz`` file by name (empty for JSON)
    file: str | None


class _Encoder:
    """Writes a result as the ``data`` of a document (see the module docstring)."""

    def __init__(self, arrays: dict[str, np.ndarray] | None) -> None:
        self.arrays = arrays  # None: JSON (arrays inline); else the .npz arrays by name
        self.seen: dict[int, str] = {}

    def value(self, x: Any, path: str) -> Any:
        if dataclasses.is_dataclass(x) and not isinstance(x, type):
            return self.shared(x, path) or {
                f.name: self.value(getattr(x, f.name), f"{path}.{f.name}".lstrip("."))
                for f in dataclasses.fields(x)
                if f.init
            }
        if isinstance(x, np.ndarray):
            return self.shared(x, path) or self.array(x, path)
        if isinstance(x, Mapping):
            return {str(k): self.value(v, f"{path}.{k}") for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [self.value(v, f"{path}[{i}]") for i, v in enumerate(x)]
        if x is None or isinstance(x, (str, bool, int, float, np.generic)):
            return json_ready(x)
        raise GraspError(path or "value", "a result, array, number, string or list", describe(x))

    def shared(self, x: Any, path: str) -> dict[str, str] | None:
        """``{"ref": path}`` when ``x`` was written before (and remember it otherwise)."""
        if id(x) in self.seen:
            return {"ref": self.seen[id(x)]}
        self.seen[id(x)] = path
        return None

    def array(self, a: np.ndarray, path: str) -> Any:
        if a.dtype.kind not in "biuf":
            raise GraspError(path, "an array of real numbers", f"dtype {a.dtype}")
        if a.size == 0:  # nested lists cannot say the shape of an empty array
            return {"empty": list(a.shape)}
        if self.arrays is None or a.ndim == 0:
            return json_ready(a)
        self.arrays[path] = np.ascontiguousarray(a)
        return {"npz": path}


def to_dict(obj: Any) -> dict[str, Any]:
    """The JSON document (a dict of JSON values) of a result: a ForcePlan, GainBounds,
    GraspPlan or :class:`ControllerSettings` (module docstring); ``json.dumps`` writes it.
    """
    return _document(obj, None)


def _document(obj: Any, arrays: dict[str, np.ndarray] | None) -> dict[str, Any]:
    kind = type(obj).__name__
    if kind not in KINDS or not dataclasses.is_dataclass(obj):
        raise GraspError("obj", f"a result of kind {', '.join(KINDS)}", type(obj).__name__)
    from handctrl import __version__

    encoder = _Encoder(arrays)
    data = encoder.value(obj, "")
    derived = {}
    for path, x in _walk(obj, ""):
        for name in DERIVED.get(type(x).__name__, ()):
            derived[f"{path}.{name}".lstrip(".")] = json_ready(getattr(x, name))
    frame = KINDS[kind][0]
    doc: dict[str, Any] = {
        "format": FORMAT,
        "kind": kind,
        "schema_version": SCHEMA_VERSION,
        "handctrl_version": __version__,
        "frame": frame,
        "frames": {frame: FRAMES[frame]},
        "units": UNITS,
        "non_finite": NON_FINITE,
        "derived": derived,
        "data": data,
    }
    doc["digest"] = _digest(doc, arrays or {})
    return doc


def _walk(x: Any, path: str) -> list[tuple[str, Any]]:
    """Every dataclass instance in ``x`` with its field path (``x`` first)."""
    if not (dataclasses.is_dataclass(x) and not isinstance(x, type)):
        return []
    out = [(path, x)]
    for f in dataclasses.fields(x):
        if f.init:
            out += _walk(getattr(x, f.name), f"{path}.{f.name}".lstrip("."))
    return out


def _digest(doc: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> str:
    """``"sha256:<hex>"`` of the document without its digest, arrays written inline."""
    body = {k: v for k, v in doc.items() if k != "digest"}
    text = json.dumps(_inline(body, arrays), sort_keys=True, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()


def _inline(x: Any, arrays: Mapping[str, np.ndarray]) -> Any:
    """``x`` with every ``{"npz": name}`` replaced by the array as nested lists."""
    if isinstance(x, Mapping):
        if set(x) == {"npz"} and x["npz"] in arrays:
            return json_ready(arrays[x["npz"]])
        return {k: _inline(v, arrays) for k, v in x.items()}
    if isinstance(x, list):
        return [_inline(v, arrays) for v in x]
    return x


# -- writing -----------------------------------------------------------------------------------
def pretty_json(value: Any, indent: int = 2, _level: int = 0) -> str:
    """JSON text for people: mappings one key a line, a list of numbers (a vector, or a row of
    a matrix) on one line; the same values as ``json.dumps(value)``. Non-finite floats are
    refused (ValueError): pass values through :func:`json_ready` first.
    """
    pad, inner = " " * (indent * _level), " " * (indent * (_level + 1))
    if isinstance(value, Mapping) and value:
        items = [
            f"{inner}{json.dumps(str(k), ensure_ascii=False)}: {pretty_json(v, indent, _level + 1)}"
            for k, v in value.items()
        ]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(value, list) and value and not all(_flat(v) for v in value):
        items = [f"{inner}{pretty_json(v, indent, _level + 1)}" for v in value]
        return "[\n" + ",\n".join(items) + f"\n{pad}]"
    return json.dumps(value, ensure_ascii=False, allow_nan=False)


def _flat(x: Any) -> bool:
    return not isinstance(x, (list, Mapping))


def _suffix(path: str | os.PathLike[str]) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        raise GraspError(
            "path", f"a file name ending in {' or '.join(SUFFIXES)}", repr(os.fspath(path))
        )
    return suffix


def save(obj: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``obj`` (a ForcePlan, GainBounds, GraspPlan or :class:`ControllerSettings`) to
    ``path``: JSON for ``.json``, arrays and a JSON header for ``.npz`` (module docstring).

    The file is written next to its place and renamed into it, so that a reader never sees half
    a file; an existing file is replaced. Returns the path.
    """
    target = Path(path)
    if target.is_dir():
        raise GraspError("path", "a file name", f"{os.fspath(target)!r}, an existing folder")
    suffix = _suffix(target)
    arrays: dict[str, np.ndarray] | None = {} if suffix == ".npz" else None
    doc = _document(obj, arrays)
    if arrays is None:
        payload = (pretty_json(doc) + "\n").encode("utf-8")
    else:
        buffer = io.BytesIO()
        header = np.array(json.dumps(doc, ensure_ascii=False))
        np.savez(
            buffer, allow_pickle=False, header=header, **{f"a/{k}": v for k, v in arrays.items()}
        )
        payload = buffer.getvalue()
    folder = target.parent if str(target.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=folder)
    try:
        with os.fdopen(fd, "wb") as out:
            out.write(payload)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


# -- reading -----------------------------------------------------------------------------------
def _fail(problem: str, file: str | None, field: str | None = None) -> ConfigError:
    return ConfigError(problem, file=file, field=field)


def read(path: str | os.PathLike[str]) -> Document:
    """Read a file written by :func:`save` and check its envelope and digest (module
    docstring); the objects are rebuilt by :func:`load`.
    """
    file = os.fspath(path)
    suffix = _suffix(path)
    arrays: dict[str, np.ndarray] = {}
    try:
        if suffix == ".json":
            doc = json.loads(Path(path).read_bytes().decode("utf-8"))
        else:
            with np.load(path, allow_pickle=False) as npz:
                if "header" not in npz.files:
                    raise _fail("not a handctrl .npz file: no 'header' entry", file)
                doc = json.loads(str(npz["header"][()]))
                arrays = {k[2:]: npz[k] for k in npz.files if k.startswith("a/")}
    except OSError as exc:
        raise _fail(f"cannot read the file: {exc.strerror or exc}", file) from None
    except UnicodeDecodeError as exc:
        raise _fail(f"not UTF-8 text (byte {exc.start})", file) from None
    except json.JSONDecodeError as exc:
        where = f"(line {exc.lineno}, column {exc.colno})"
        raise _fail(f"not valid JSON: {exc.msg} {where}", file) from None
    except ValueError as exc:  # numpy: not a zip file, or an object array
        raise _fail(f"not a valid .npz file ({exc})", file) from None
    return _envelope(doc, arrays, file)


def _envelope(doc: Any, arrays: dict[str, np.ndarray], file: str | None) -> Document:
    """The checked envelope of a document (format, kind, version, frame, digest)."""
    if not isinstance(doc, Mapping) or doc.get("format") != FORMAT:
        raise _fail(f"not a handctrl file: expected a mapping with format: {FORMAT!r}", file)
    kind = doc.get("kind")
    if kind not in KINDS:
        raise _fail(f"expected one of {', '.join(KINDS)}, got {describe(kind)}", file, "kind")
    version = doc.get("schema_version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise _fail(f"expected an integer >= 1, got {describe(version)}", file, "schema_version")
    if version > SCHEMA_VERSION:
        raise _fail(
            f"written by a newer handctrl ({doc.get('handctrl_version')}, schema version "
            f"{version}); this one reads version {SCHEMA_VERSION}: upgrade handctrl",
            file,
            "schema_version",
        )
    frame = KINDS[kind][0]
    if doc.get("frame") != frame:
        raise _fail(
            f"expected {frame!r} (a {kind} is in the {frame} frame), got {describe(doc.get('frame'))}",
            file,
            "frame",
        )
    digest = doc.get("digest")
    if digest is not None and digest != _digest(doc, arrays):
        raise _fail(
            "the file was changed after it was saved (its content does not match its digest); "
            "save it again from the result, or delete the digest entry to load an edited file "
            "(it is then re-validated and re-checked)",
            file,
            "digest",
        )
    data, derived = doc.get("data"), doc.get("derived", {})
    if not isinstance(data, Mapping):
        raise _fail(f"expected a mapping of fields, got {describe(data)}", file, "data")
    if not isinstance(derived, Mapping):
        raise _fail(f"expected a mapping, got {describe(derived)}", file, "derived")
    return Document(kind, version, frame, dict(data), dict(derived), arrays, file)


def load(path: str | os.PathLike[str] | Document, kind: type[T]) -> T:
    """Read ``path`` (a ``.json`` or ``.npz`` file written by :func:`save`, or a
    :class:`Document`) as an object of class ``kind``, rebuilt and re-checked (module
    docstring). Raises :class:`~handctrl.errors.ConfigError` naming the file and the field.
    """
    doc = path if isinstance(path, Document) else read(path)
    if doc.kind != kind.__name__:
        raise _fail(
            f"this file holds a {doc.kind}; load it with {doc.kind}.load, not {kind.__name__}",
            doc.file,
            "kind",
        )
    decoder = _Decoder(doc)
    obj = decoder.build(kind, doc.data, "data")
    _recheck(obj, doc)
    return typing.cast(T, obj)


def from_dict(kind: type[T], document: Mapping[str, Any]) -> T:
    """An object of class ``kind`` from its document (:func:`to_dict`): checked and rebuilt as
    :func:`load` does.
    """
    return load(_envelope(document, {}, None), kind)


# -- rebuilding from the field types -----------------------------------------------------------
class _Decoder:
    """Rebuilds the objects of a document from the types of their fields."""

    def __init__(self, doc: Document) -> None:
        self.doc = doc
        self.done: dict[str, Any] = {}  # path -> rebuilt object (for refs)

    def fail(self, path: str, problem: str) -> ConfigError:
        return _fail(problem, self.doc.file, path)

    def build(self, cls: type, data: Any, path: str) -> Any:
        """An instance of the dataclass ``cls`` from its mapping of fields."""
        if not isinstance(data, Mapping):
            raise self.fail(path, f"expected a mapping of the fields of {cls.__name__}")
        hints = typing.get_type_hints(cls)
        fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
        unknown = sorted(set(data) - set(fields))
        if unknown:
            raise self.fail(
                f"{path}.{unknown[0]}",
                f"unknown field of {cls.__name__}; its fields: {', '.join(fields)}",
            )
        kwargs = {}
        for name, f in fields.items():
            sub = f"{path}.{name}"
            if name in data:
                kwargs[name] = self.value(hints[name], data[name], sub)
            elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise self.fail(sub, f"required field of {cls.__name__} is missing")
        try:
            return cls(**kwargs)
        except GraspError as exc:
            raise self.fail(f"{path}.{exc.argument}".lstrip("."), _text(exc)) from None

    def value(self, tp: Any, x: Any, path: str) -> Any:
        if isinstance(x, Mapping) and set(x) == {"ref"}:
            ref = f"data.{x['ref']}".rstrip(".") if x["ref"] else "data"
            if ref not in self.done:
                raise self.fail(path, f"refers to {x['ref']!r}, which is not written before it")
            return self.done[ref]
        out = self.typed(tp, x, path)
        self.done[path] = out
        return out

    def typed(self, tp: Any, x: Any, path: str) -> Any:
        origin, args = typing.get_origin(tp), typing.get_args(tp)
        if tp is Any:
            return self.anything(x, path)
        if origin in (Union, types.UnionType):
            if x is None and type(None) in args:
                return None
            problems = []
            for arg in (a for a in args if a is not type(None)):
                try:
                    return self.typed(arg, x, path)
                except ConfigError as exc:
                    problems.append(exc.problem)
            raise self.fail(path, problems[0] if problems else f"expected null, got {describe(x)}")
        if origin is Literal:
            if x not in args:
                raise self.fail(
                    path, f"expected one of {', '.join(map(repr, args))}, got {describe(x)}"
                )
            return x
        if tp is np.ndarray or origin is np.ndarray:
            return self.array(x, path)
        if origin in (tuple, Sequence) or tp is tuple:
            if not isinstance(x, list):
                raise self.fail(path, f"expected a list, got {describe(x)}")
            item = args[0] if args else Any
            return tuple(self.value(item, v, f"{path}[{i}]") for i, v in enumerate(x))
        if isinstance(tp, type) and dataclasses.is_dataclass(tp):
            return self.build(tp, x, path)
        return self.scalar(tp, x, path)

    def scalar(self, tp: Any, x: Any, path: str) -> Any:
        if tp is bool:
            if not isinstance(x, bool):
                raise self.fail(path, f"expected true or false, got {describe(x)}")
            return x
        if tp is int:
            if isinstance(x, bool) or not isinstance(x, int):
                raise self.fail(path, f"expected an integer, got {describe(x)}")
            return x
        if tp is float:
            return self.number(x, path)
        if tp is str:
            if not isinstance(x, str):
                raise self.fail(path, f"expected a string, got {describe(x)}")
            return x
        raise self.fail(path, f"cannot read a field of type {tp!r}")

    def number(self, x: Any, path: str) -> float:
        if isinstance(x, str) and x in ("inf", "-inf", "nan"):
            return float(x)
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise self.fail(path, f'expected a number (or "inf", "-inf", "nan"), got {describe(x)}')
        return float(x)

    def array(self, x: Any, path: str) -> np.ndarray:
        if isinstance(x, Mapping) and set(x) == {"empty"}:
            shape = x["empty"]
            if not (
                isinstance(shape, list)
                and all(isinstance(k, int) and not isinstance(k, bool) and k >= 0 for k in shape)
                and 0 in shape
            ):
                raise self.fail(
                    path, f"expected the shape of an empty array, got {describe(shape)}"
                )
            a = np.zeros(shape)
            a.setflags(write=False)
            return a
        if isinstance(x, Mapping) and set(x) == {"npz"}:
            if x["npz"] not in self.doc.arrays:
                raise self.fail(path, f"the array {x['npz']!r} is not in the file")
            a = np.array(self.doc.arrays[x["npz"]])
            if a.dtype.kind not in "biuf":
                raise self.fail(path, f"expected an array of numbers, got dtype {a.dtype}")
        else:
            try:
                a = np.array(_floats(x), dtype=np.float64)
            except (TypeError, ValueError):
                raise self.fail(
                    path, "expected a number or a rectangular nested list of numbers"
                ) from None
        a.setflags(write=False)
        return a

    def anything(self, x: Any, path: str) -> Any:
        """A field typed ``Any``: an array for a list, a number, a string, or None."""
        if isinstance(x, list) or (isinstance(x, Mapping) and set(x) in ({"npz"}, {"empty"})):
            return self.array(x, path)
        if isinstance(x, str) and x in ("inf", "-inf", "nan"):
            return float(x)
        if isinstance(x, Mapping):
            return {k: self.anything(v, f"{path}.{k}") for k, v in x.items()}
        return x


def _floats(x: Any) -> Any:
    """Nested lists with ``"inf"``/``"-inf"``/``"nan"`` read as floats (anything else as is)."""
    if isinstance(x, list):
        return [_floats(v) for v in x]
    if isinstance(x, str):
        if x in ("inf", "-inf", "nan"):
            return float(x)
        raise ValueError(x)
    if isinstance(x, bool) or x is None:
        raise ValueError(x)
    return x


def _text(exc: GraspError) -> str:
    """The message of a GraspError without its leading ``"<argument>: "``."""
    text = str(exc)
    return text[len(exc.argument) + 2 :] if text.startswith(f"{exc.argument}: ") else text


def _recheck(obj: Any, doc: Document) -> None:
    """Every object with a ``check()`` passes it (unless its status is "infeasible"), every
    object with a ``recomputed()`` (a GainBounds: the window re-computed from its inputs) agrees
    with it, and every derived value agrees with the loaded object's (module docstring).
    """
    for path, x in _walk(obj, ""):
        field = f"data.{path}".rstrip(".")
        redo = getattr(x, "recomputed", None)
        if callable(redo):
            try:
                fresh = redo()
            except GraspError as exc:
                raise _fail(
                    f"cannot be re-computed from its inputs: {exc}", doc.file, field
                ) from None
            if fresh is not None:  # (None: the object does not hold all its inputs)
                _compare(x, fresh, field, doc.file)
        check = getattr(x, "check", None)
        if callable(check) and getattr(x, "status", None) != "infeasible":
            try:
                outcome = check()
            except GraspError as exc:
                raise _fail(
                    f"the loaded {type(x).__name__} cannot be checked: {_text(exc)}",
                    doc.file,
                    f"{field}.{exc.argument}",
                ) from None
            if not outcome:
                problems = "; ".join(getattr(outcome, "problems", ())) or "check() failed"
                raise _fail(
                    f"the loaded {type(x).__name__} fails its check: {problems}", doc.file, field
                )
    for path, stored in doc.derived.items():
        *parents, name = path.split(".")
        owner = obj
        for p in parents:
            owner = getattr(owner, p, None)
        if owner is None or not hasattr(owner, name):
            raise _fail(
                f"no such property of the loaded {type(obj).__name__}", doc.file, f"derived.{path}"
            )
        fresh = json_ready(getattr(owner, name))
        if not _agree(stored, fresh):
            raise _fail(
                f"the file says {stored!r}, the loaded object gives {fresh!r}",
                doc.file,
                f"derived.{path}",
            )


def _compare(saved: Any, fresh: Any, path: str, file: str | None) -> None:
    """Every number, flag and array of ``saved`` agrees with ``fresh`` (strings aside)."""
    if dataclasses.is_dataclass(saved) and not isinstance(saved, type):
        if saved is fresh:
            return
        for f in dataclasses.fields(saved):
            if f.init:
                _compare(getattr(saved, f.name), getattr(fresh, f.name), f"{path}.{f.name}", file)
        return
    if isinstance(saved, np.ndarray) or isinstance(fresh, np.ndarray):
        a, b = np.asarray(saved), np.asarray(fresh)
        scale = float(np.abs(b[np.isfinite(b)]).max(initial=0.0))
        same = a.shape == b.shape and bool(
            np.allclose(a, b, rtol=DERIVED_RTOL, atol=1e-12 * scale, equal_nan=True)
        )
    elif isinstance(saved, str) or saved is None or fresh is None:
        same = isinstance(saved, str) or saved is fresh
    else:
        same = _agree(json_ready(saved), json_ready(fresh))
    if not same:
        raise _fail(
            f"the file says {describe(saved)}, its inputs give {describe(fresh)}: the saved "
            f"result was changed, or computed by another version of handctrl",
            file,
            path,
        )


def _agree(a: Any, b: Any) -> bool:
    """Equal JSON values, numbers within :data:`DERIVED_RTOL`."""
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or isinstance(b, str):
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(a, b, rel_tol=DERIVED_RTOL, abs_tol=1e-300)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_agree(x, y) for x, y in zip(a, b, strict=True))
    return a == b


# -- controller settings -----------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ControllerSettings:
    r"""What a :class:`~handctrl.HandController` is built from, in the **palm frame**: the file a
    planning process writes and a control process loads.

    Parameters
    ----------
    targets
        Desired fingertip (pad centre, or contact point with ``control_point="contact"``)
        positions x_d (n, 3) [m], palm frame.
    forces
        Forces f_d (n, 3) [N] each finger applies **on the object**, palm frame.
    kp, kv
        Fingertip stiffness [N/m] and damping [N·s/m]: a number, (n,) or (n, 3, 3) (palm frame).
    mode
        ``"cartesian"`` (fingertip springs) or ``"joint"`` (linearised at ``q_target``).
    null_kp, null_kv
        Posture stiffness [N·m/rad] and damping [N·m·s/rad] in the fingers' null space.
    q_target
        The planned configuration q_d (nq,) [rad] (model order), or None (needed by ``"joint"``).
    q_posture
        The null-space posture (nq,) [rad]; None: ``q_target``.
    hand
        The hand's name (:attr:`~handctrl.Hand.name`), checked by :meth:`check_hand`; or None.
    fingers
        The finger driven by each row of ``targets`` (n names: all the hand's fingers, or a
        subset whose other fingers the controller holds idle), or None.
    joint_names
        The joint order of ``q_target`` and ``q_posture`` (the hand's model order), or None.
    control_point
        ``"pad"`` (the pad centres) or ``"contact"`` (the material contact points).
    transform_object_to_palm
        The object pose (4, 4) the plan was made for (:math:`p_{palm} = R p_{obj} + t`), or None.
    frame
        Always ``"palm"``.
    """

    targets: FloatArray
    forces: FloatArray
    kp: FloatArray
    kv: FloatArray
    mode: Literal["cartesian", "joint"] = "cartesian"
    null_kp: float = 0.0
    null_kv: float = 0.0
    q_target: FloatArray | None = None
    q_posture: FloatArray | None = None
    hand: str | None = None
    fingers: tuple[str, ...] | None = None
    joint_names: tuple[str, ...] | None = None
    control_point: Literal["pad", "contact"] = "pad"
    transform_object_to_palm: FloatArray | None = None
    frame: Literal["palm"] = "palm"

    def __post_init__(self) -> None:
        x = as_vectors("targets", self.targets)
        f = as_vectors("forces", self.forces)
        same_shape("targets", x, "forces", f)
        n = x.shape[0]
        fixed: dict[str, Any] = {"targets": read_only(x), "forces": read_only(f)}
        for name in ("kp", "kv"):
            value = getattr(self, name)
            as_gains(name, value, n, strict=False)  # a number, (n,) or (n, 3, 3), >= 0
            fixed[name] = read_only(as_float_array(name, value))
        as_choice("mode", self.mode, ("cartesian", "joint"))
        as_choice("control_point", self.control_point, ("pad", "contact"))
        as_choice("frame", self.frame, ("palm",))
        fixed["null_kp"] = as_scalar("null_kp", self.null_kp, minimum=0.0)
        fixed["null_kv"] = as_scalar("null_kv", self.null_kv, minimum=0.0)
        for name in ("q_target", "q_posture"):
            q = getattr(self, name)
            if q is not None:
                fixed[name] = read_only(as_float_array(name, q, ndim=1))
        if self.mode == "joint" and self.q_target is None:
            raise GraspError("q_target", "the planned configuration (joint mode)", "None")
        if self.transform_object_to_palm is not None:
            fixed["transform_object_to_palm"] = read_only(
                as_transform("transform_object_to_palm", self.transform_object_to_palm)
            )
        for name, count in (("fingers", n), ("joint_names", None)):
            names = getattr(self, name)
            if names is None:
                continue
            if not all(isinstance(s, str) for s in names) or (
                count is not None and len(names) != count
            ):
                want = f"{count} names (one per row of targets)" if count else "names (strings)"
                raise GraspError(name, want, describe(names))
            fixed[name] = tuple(names)
        if self.hand is not None and not isinstance(self.hand, str):
            raise GraspError("hand", "the hand's name (a string) or None", describe(self.hand))
        for name, value in fixed.items():
            object.__setattr__(self, name, value)

    @property
    def n(self) -> int:
        """Number of driven fingers (rows of ``targets``)."""
        return int(self.targets.shape[0])

    def check_hand(self, hand: Any) -> None:
        """Raise a GraspError when ``hand`` (a :class:`~handctrl.Hand`) is not the one these
        settings were made for: its name, the contact fingers (all of them, or a subset held
        with the others idle) and the configuration size.
        """
        name = getattr(hand, "name", None)
        if self.hand is not None and name != self.hand:
            raise GraspError("hand", f"the hand {self.hand!r} of the settings", repr(name))
        fingers = tuple(getattr(hand, "fingers", ()))
        if self.fingers is not None and fingers and not set(self.fingers) <= set(fingers):
            raise GraspError(
                "hand", f"a hand with the fingers {list(self.fingers)}", str(list(fingers))
            )
        n = int(getattr(hand, "n", self.n))
        if self.fingers is None and n != self.n:
            raise GraspError("hand", f"a hand with {self.n} fingers", f"{n} fingers")
        nq = getattr(hand, "nq", None)
        for q_name in ("q_target", "q_posture"):
            q = getattr(self, q_name)
            if q is not None and nq is not None and q.shape != (nq,):
                raise GraspError(q_name, f"shape ({nq},) for {name}", f"shape {q.shape}")

    def arguments(self) -> dict[str, Any]:
        """The keyword arguments of :class:`~handctrl.HandController` after the hand:
        ``HandController(hand, **settings.arguments())``.
        """
        out: dict[str, Any] = {
            "targets": self.targets,
            "forces": self.forces,
            "kp": self.kp if self.kp.ndim else float(self.kp),
            "kv": self.kv if self.kv.ndim else float(self.kv),
            "mode": self.mode,
            "null_kp": self.null_kp,
            "null_kv": self.null_kv,
            "q_target": self.q_target,
        }
        if self.fingers is not None:
            out["fingers"] = self.fingers  # the contact fingers; the others are held idle
        if self.q_posture is not None:
            out["q_posture"] = self.q_posture
        return out

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of these settings (:func:`to_dict`)."""
        return to_dict(self)

    @classmethod
    def from_dict(cls, document: Mapping[str, Any]) -> ControllerSettings:
        """Settings from their document (:func:`from_dict`): re-validated."""
        return from_dict(cls, document)

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the settings to a ``.json`` or ``.npz`` file (:func:`save`)."""
        return save(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ControllerSettings:
        """Read settings written by :meth:`save` (:func:`load`): re-validated."""
        return load(path, cls)
