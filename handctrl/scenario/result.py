"""The built scenario, :class:`Scenario`: its data and frames, and what one does with it.

:func:`~handctrl.scenario.build_scenario` returns a :class:`Scenario` (alias
:data:`ScenarioResult`): the frozen :class:`~handctrl.scenario.data.ScenarioData` (problem,
placement, plan, palm-frame contacts and forces) with four methods, each handing the work to the
module that does it — :meth:`Scenario.controller_gains` and :meth:`Scenario.controller`
(:mod:`~handctrl.scenario.control`), :meth:`Scenario.show` (:mod:`~handctrl.scenario.view`) and
:meth:`Scenario.summary` (:mod:`~handctrl.scenario.report`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from handctrl.scenario.control import (
    ControllerGains,
    controller_gains,
    controller_settings,
    hand_controller,
)
from handctrl.scenario.data import ScenarioData
from handctrl.scenario.report import scenario_summary

if TYPE_CHECKING:
    from handctrl.control import HandController
    from handctrl.files import ControllerSettings
    from handctrl.viewer import GraspViewer

__all__ = ["Scenario", "ScenarioResult"]


class Scenario(ScenarioData):
    r"""A built scenario (:func:`~handctrl.scenario.build_scenario`): the problem, its placement
    and its plan (attributes: :class:`~handctrl.scenario.data.ScenarioData`).

    The contacts and forces are planned in the object frame (``grasp``, ``grasp_plan``) and
    available in the palm frame (``points_in_palm``, ``normals_in_palm``, ``forces_in_palm``).
    """

    def controller_gains(self) -> ControllerGains:
        """(k_p [N/m], k_v [N·s/m], why) for the controller
        (:func:`~handctrl.scenario.control.controller_gains`).
        """
        return controller_gains(
            self.grasp_plan, self.config.controller, name=self.source or self.name
        )

    def controller(self, *, control_point: str | None = None, **overrides: Any) -> HandController:
        """The :class:`~handctrl.HandController` of a hand scenario: fingertip springs k_p
        (:meth:`controller_gains`) around the placement's fingertips and the planned forces in
        the palm frame, with the null-space posture at the placement's q. ``control_point``
        ("pad" or "contact"; default: the config's ``controller.control_point``) chooses the
        driven points; ``overrides`` are passed to HandController (e.g. ``mode="joint"``)
        (:func:`~handctrl.scenario.control.hand_controller`).
        """
        return hand_controller(self, control_point=control_point, **overrides)

    def controller_settings(
        self, *, control_point: str | None = None, **overrides: Any
    ) -> ControllerSettings:
        """What the controller of a hand scenario is built from, in the palm frame
        (:func:`~handctrl.scenario.control.controller_settings`): ``.save(path)`` writes them
        for a control process, which builds the controller with
        :func:`~handctrl.scenario.control.settings_controller`.
        """
        return controller_settings(self, control_point=control_point, **overrides)

    def show(
        self,
        viewer: GraspViewer | None = None,
        *,
        scale: float | None = None,
        camera: str | None = None,
        azimuth: float | None = None,
        elevation: float | None = None,
    ) -> GraspViewer:
        """Draw the scenario into ``viewer`` (a new :class:`~handctrl.viewer.GraspViewer` with
        the hand if None) and return it; ``camera`` ("front", "side", "top", "iso") and
        ``azimuth``/``elevation`` [deg] choose the view
        (:func:`~handctrl.scenario.view.show_scenario`).
        """
        from handctrl.scenario.view import show_scenario  # meshcat loads on first use

        return show_scenario(
            self, viewer, scale=scale, camera=camera, azimuth=azimuth, elevation=elevation
        )

    def summary(self) -> dict[str, Any]:
        """A JSON-ready dictionary of the scenario
        (:func:`~handctrl.scenario.report.scenario_summary`).
        """
        return scenario_summary(self)

    def __repr__(self) -> str:
        hand = "bare" if self.hand is None else self.hand.name
        return f"Scenario({self.name!r}, {hand}, n={self.grasp.n}, status={self.status!r})"


#: Another name for :class:`Scenario`, the result of :func:`~handctrl.scenario.build_scenario`.
ScenarioResult = Scenario
