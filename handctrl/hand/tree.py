r"""Fingers read from a hand's kinematic tree: which joints move which fingertip.

A fingertip frame's chain is the list of joints from the root (the palm frame) down to the
frame's parent joint. A joint on exactly one chain belongs to that finger; a joint on several
chains (e.g. a wrist) is common to them. Only 1-DoF joints (nq = nv) are supported, so the joint
indices ``model.idx_vs[j]`` are valid in q and in v.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from handctrl._validation import describe
from handctrl.errors import GraspError

__all__ = ["finger_joint_groups", "fingertip_names"]


def fingertip_names(model: pin.Model, fingertips: Any) -> tuple[str, ...]:
    """``fingertips`` (a frame name or several) as a tuple of existing frame names, or a
    GraspError naming ``fingertips``.
    """
    if isinstance(fingertips, str):
        tips: tuple[Any, ...] = (fingertips,)
    elif isinstance(fingertips, (list, tuple)):
        tips = tuple(fingertips)
    else:
        raise GraspError(
            "fingertips", "a frame name or a list of frame names", describe(fingertips)
        )
    if not tips or not all(isinstance(t, str) for t in tips):
        raise GraspError("fingertips", "a non-empty list of frame names", describe(tips))
    repeated = sorted({t for t in tips if tips.count(t) > 1})
    if repeated:
        raise GraspError(
            "fingertips", "distinct frame names (one per finger)", f"{repeated} repeated"
        )
    for t in tips:
        if not model.existFrame(t):
            near = [f.name for f in model.frames if "tip" in f.name.lower()][:8]
            raise GraspError(
                "fingertips",
                "existing frame names",
                repr(t),
                detail=f"no frame named {t!r} in the model (frames with 'tip' in the name: {near})",
            )
    return tips


def finger_joint_groups(
    model: pin.Model, tip_ids: tuple[int, ...], tips: tuple[str, ...]
) -> tuple[tuple[npt.NDArray[np.int64], ...], tuple[int, ...]]:
    """Per finger, the read-only indices of its own joints, and the sorted indices of the joints
    shared by several fingers; a fingertip without a joint of its own raises a GraspError.
    """
    chains = []
    for fid in tip_ids:
        j, chain = int(model.frames[fid].parentJoint), []
        while j > 0:
            chain.append(j)
            j = int(model.parents[j])
        chains.append(chain[::-1])
    counts: dict[int, int] = {}
    for chain in chains:
        for j in chain:
            counts[j] = counts.get(j, 0) + 1
    groups = []
    for i, chain in enumerate(chains):
        own = [int(model.idx_vs[j]) for j in chain if counts[j] == 1]
        if not own:
            raise GraspError(
                "fingertips",
                "one frame per finger",
                repr(tips[i]),
                detail=f"fingertip {tips[i]!r} has no joint of its own",
            )
        group = np.asarray(own, dtype=np.int64)
        group.setflags(write=False)
        groups.append(group)
    common = tuple(sorted(int(model.idx_vs[j]) for j, c in counts.items() if c > 1))
    return tuple(groups), common
