r"""The hand registry in ``robots/``: one YAML file per hand, read into a frozen :class:`HandSpec`.

A registry entry names the URDF (``urdf.source``: ``example-robot-data`` or ``robots``, and
``urdf.path``), the pad radius, the fingers (name, fingertip frame, own joints in the kinematic
tree's order, ``q_default`` and ``q_pregrasp`` [rad]), an optional torque limit [N·m] and an
optional suggested grasp (:class:`GraspHint`: object position [m], ``rpy`` [rad], contact
directions, the shape and size it was tuned for). :func:`known_hands` lists the entries,
:func:`hand_spec` reads one; :meth:`Hand.from_registry <handctrl.hand.Hand.from_registry>` builds
the hand from it (this module knows nothing of Pinocchio models). Bad entries raise a ConfigError
naming the file and the field.
"""

from __future__ import annotations

import functools
import importlib.metadata
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from handctrl._resources import package_data_dir
from handctrl._validation import FloatArray, as_vector3, as_vectors, read_only
from handctrl.errors import ConfigError, GraspError
from handctrl.theory.spatial import rpy_to_matrix

__all__ = [
    "FingerSpec",
    "GraspHint",
    "HandSpec",
    "example_robot_data_share",
    "hand_spec",
    "known_hands",
    "robots_dir",
]


@dataclass(frozen=True)
class GraspHint:
    r"""A hand's suggested grasp (from its registry entry), used by the default placement.

    ``position`` (3,) [m] and ``rotation`` (3, 3) give the object frame in the palm frame;
    ``directions`` (n, 3) are rays from the object's centre (normalised when the registry is
    read), one per finger, along which the contacts are taken (``shape.surface_point``);
    ``shape`` and ``size`` name the object it was tuned for (``"sphere"``: radius, ``"cube"``:
    edge length [m]).
    """

    position: FloatArray
    rotation: FloatArray
    directions: FloatArray
    shape: str
    size: float


@dataclass(frozen=True)
class FingerSpec:
    """One finger of a registry entry: its name, fingertip frame, own joints (kinematic tree
    order) and their default and pre-grasp positions [rad] (one per joint).
    """

    name: str
    tip: str
    joints: tuple[str, ...]
    q_default: tuple[float, ...]
    q_pregrasp: tuple[float, ...]


@dataclass(frozen=True)
class HandSpec:
    """A registry entry as read from its YAML file (:func:`hand_spec`), before any model is built.

    Attributes
    ----------
    name
        The hand's name.
    urdf
        The URDF file (resolved, exists).
    pad_radius
        Fingertip pad radius [m], a number or one per finger (checked by the Hand).
    fingers
        The fingers in contact order.
    torque_limit
        |τ| limit [N·m], a number or one per joint, or None (the URDF's efforts).
    grasp
        The suggested grasp, or None.
    file
        The YAML file it was read from (for error messages).
    driver_joints
        The joint names in the order the hand's driver publishes them, or None (checked by
        the Hand against the model's joints).
    """

    name: str
    urdf: Path
    pad_radius: Any
    fingers: tuple[FingerSpec, ...]
    torque_limit: Any
    grasp: GraspHint | None
    file: str
    driver_joints: tuple[str, ...] | None = None


@functools.lru_cache(maxsize=1)
def example_robot_data_share() -> Path:
    """The ``share`` folder of the data-only example-robot-data distribution (Pinocchio's
    ``package_dirs`` for ``package://example-robot-data/robots/...`` URIs).
    """
    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError:
        files = []
    for entry in files:
        parts = entry.parts
        if "example-robot-data" in parts and "share" in parts:
            path = Path(str(entry.locate())).resolve()
            while path.name != "example-robot-data" and path != path.parent:
                path = path.parent
            if (path / "robots").is_dir():
                return path.parent
    raise GraspError(
        "package_dirs",
        "the 'example-robot-data' package installed (its robots folder)",
        "not found",
    )


@functools.lru_cache(maxsize=1)
def robots_dir() -> Path:
    """The folder of the hand registry: the installed package data ``handctrl.robots`` (a wheel
    install), else ``robots/`` next to the package (a source checkout or an editable install).
    """
    path, candidates = package_data_dir("handctrl.robots", "robots")
    if path is not None:
        return path
    raise GraspError(
        "name",
        "the hand registry (robots/*.yaml) next to handctrl or as package data 'handctrl.robots'",
        f"none in {[str(c) for c in candidates]}",
    )


def known_hands() -> tuple[str, ...]:
    """Names of the hands in the registry (``Hand.from_registry(name)``)."""
    return tuple(sorted(p.stem for p in robots_dir().glob("*.yaml")))


def _field(entry: Any, key: str, file: str) -> Any:
    if not isinstance(entry, dict):
        raise ConfigError(
            f"expected a mapping with {key!r}, got {type(entry).__name__}", file=file, field=key
        )
    if key not in entry:
        raise ConfigError("missing field", file=file, field=key)
    return entry[key]


def _urdf_path(entry: dict[str, Any], file: str) -> Path:
    source = _field(entry, "source", file)
    rel = str(_field(entry, "path", file))
    if source == "example-robot-data":
        path = example_robot_data_share() / "example-robot-data" / "robots" / rel
    elif source == "robots":
        path = robots_dir() / rel
    else:
        raise ConfigError(
            f"expected 'example-robot-data' or 'robots', got {source!r}",
            file=file,
            field="urdf.source",
        )
    if not path.is_file():
        raise ConfigError(f"no such file {path}", file=file, field="urdf.path")
    return path


def _finger(entry: Any, k: int, file: str) -> FingerSpec:
    joints = tuple(str(j) for j in _field(entry, "joints", file))
    poses = []
    for key in ("q_default", "q_pregrasp"):
        pose = tuple(float(x) for x in _field(entry, key, file))
        if len(pose) != len(joints):
            raise ConfigError(
                f"expected {len(joints)} values", file=file, field=f"fingers[{k}].{key}"
            )
        poses.append(pose)
    name, tip = str(_field(entry, "name", file)), str(_field(entry, "tip", file))
    return FingerSpec(name, tip, joints, poses[0], poses[1])


def _grasp_hint(entry: Any, file: str) -> GraspHint:
    directions = as_vectors("grasp.directions", _field(entry, "directions", file))
    rotation = rpy_to_matrix(as_vector3("grasp.rpy", entry.get("rpy", (0, 0, 0))))
    directions = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    return GraspHint(
        read_only(as_vector3("grasp.position", _field(entry, "position", file))),
        read_only(rotation),
        read_only(directions),
        str(entry.get("shape", "")),
        float(entry.get("size", 0.0)),
    )


def hand_spec(name: str) -> HandSpec:
    """The registry entry ``name`` (one of :func:`known_hands`) read into a :class:`HandSpec`;
    an unknown name raises a GraspError listing the known ones, a bad entry a ConfigError.
    """
    names = known_hands()
    if not isinstance(name, str) or name not in names:
        raise GraspError("name", f"a known hand (one of {', '.join(names)})", repr(name))
    file = str(robots_dir() / f"{name}.yaml")
    with open(file, encoding="utf-8") as fh:
        entry = yaml.safe_load(fh)
    if not isinstance(entry, dict):
        raise ConfigError("expected a mapping", file=file)
    fingers = tuple(_finger(f, k, file) for k, f in enumerate(_field(entry, "fingers", file)))
    grasp = entry.get("grasp")
    driver = entry.get("driver_joints")
    if driver is not None and not (
        isinstance(driver, list) and all(isinstance(j, str) for j in driver)
    ):
        raise ConfigError("expected a list of joint names", file=file, field="driver_joints")
    return HandSpec(
        name=str(entry.get("name", name)),
        urdf=_urdf_path(_field(entry, "urdf", file), file),
        pad_radius=_field(entry, "pad_radius", file),
        fingers=fingers,
        torque_limit=entry.get("torque_limit"),
        grasp=None if grasp is None else _grasp_hint(grasp, file),
        file=file,
        driver_joints=None if driver is None else tuple(driver),
    )
