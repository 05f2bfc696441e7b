r"""What a built scenario is: the problem, its placement and its plan, in the object and palm frames.

:class:`ScenarioData` is frozen data — the validated config, the shape, the hand and its
placement, the :class:`~handctrl.Grasp` in the object frame, the planner's options and the
:class:`~handctrl.GraspPlan` — and the frame conversions. With the object pose
:math:`p_{palm} = R\,p_{obj} + t` (``transform_object_to_palm``) the contacts and forces in the
palm frame are :math:`c_i = R\rho_i + t`, :math:`n_{palm} = R n_i`, :math:`f_{palm} = R f_i`,
and gravity in the object frame is :math:`R^T g`.

What one does with a scenario — choose the controller's gains, draw it, summarise it — lives in
:mod:`~handctrl.scenario.control`, :mod:`~handctrl.scenario.view` and
:mod:`~handctrl.scenario.report`, which read this data;
:class:`~handctrl.scenario.Scenario` adds them as methods.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from handctrl._validation import FloatArray
from handctrl.gains import GraspPlan, GraspStatus
from handctrl.planning import Grasp, PlanOptions
from handctrl.scenario.schema import ScenarioConfig
from handctrl.shapes import Shape

if TYPE_CHECKING:
    from handctrl.hand import Hand, Placement

__all__ = ["ScenarioData"]


@dataclass(frozen=True, eq=False)
class ScenarioData:
    r"""A built scenario's data (:func:`~handctrl.scenario.build_scenario`) and its frames.

    Attributes
    ----------
    config
        The validated :class:`~handctrl.scenario.ScenarioConfig`.
    shape
        The object (:mod:`handctrl.shapes`), centred at its centre of mass.
    hand
        The :class:`~handctrl.Hand` (its gravity set to the scenario's), or None.
    placement
        The :class:`~handctrl.Placement` (hand configuration q, fingertip targets), or None for a
        bare grasp.
    grasp
        The :class:`~handctrl.Grasp` in the **object frame** (wrench = the weight, eq. 1).
    transform_object_to_palm
        (4, 4): :math:`p_{palm} = R p_{obj} + t`.
    grasp_plan
        The :class:`~handctrl.GraspPlan` (forces in the object frame, gains, status).
    forces_given
        Whether the forces were given by the config (analysed) rather than planned.
    timings
        Wall times [s] of the build steps: ``hand``, ``placement``, ``plan``, ``total``.
    plan_options
        The :class:`~handctrl.PlanOptions` of the config's ``forces`` section (and ``planar``):
        re-plan with ``plan_options.replace(...)``.
    gain_options
        The keywords of :func:`~handctrl.gain_bounds` for the config's ``contact_model`` (the
        model, and the pads of the pad models): size other gains with ``**gain_options``.
    """

    config: ScenarioConfig
    shape: Shape
    hand: Hand | None
    placement: Placement | None
    grasp: Grasp
    transform_object_to_palm: FloatArray
    grasp_plan: GraspPlan
    forces_given: bool
    timings: Mapping[str, float]
    plan_options: PlanOptions
    gain_options: Mapping[str, Any] = field(default_factory=dict)

    # -- names and verdict -----------------------------------------------------------------
    @property
    def name(self) -> str:
        """The scenario's name (else its file's stem)."""
        return self.config.title

    @property
    def source(self) -> str | None:
        """The file the scenario was read from."""
        return self.config.source

    @property
    def status(self) -> GraspStatus:
        """The plan's status: stable, stabilized, no_compatible_gain or infeasible."""
        return self.grasp_plan.status

    @property
    def label(self) -> str:
        """Short status text, e.g. ``"stabilized by k_p = 70 N/m"``."""
        return self.grasp_plan.label

    @property
    def planar(self) -> bool:
        """Whether the problem is in-plane (the config's ``planar``)."""
        return self.config.planar

    @property
    def duration(self) -> float:
        """Length of the demo run [s] (``controller.duration``; 0.5 s by default)."""
        return 0.5 if self.config.controller is None else self.config.controller.duration

    # -- the palm frame --------------------------------------------------------------------
    @property
    def rotation(self) -> FloatArray:
        """R (3, 3) of ``transform_object_to_palm``."""
        return self.transform_object_to_palm[:3, :3]

    @property
    def points_in_palm(self) -> FloatArray:
        r"""Contact points :math:`R\rho_i + t` (n, 3) [m]."""
        T = self.transform_object_to_palm
        return self.grasp.points @ T[:3, :3].T + T[:3, 3]

    @property
    def normals_in_palm(self) -> FloatArray:
        """Inward unit normals :math:`R n_i` (n, 3)."""
        return self.grasp.normals @ self.rotation.T

    @property
    def forces_in_palm(self) -> FloatArray:
        """Planned (or given) finger forces on the object :math:`R f_i` (n, 3) [N]."""
        return self.grasp_plan.forces @ self.rotation.T

    @property
    def gravity_in_object(self) -> FloatArray:
        """Gravity in the object frame :math:`R^T g` (3,) [m/s²]."""
        return self.rotation.T @ np.asarray(self.config.gravity, dtype=np.float64)
