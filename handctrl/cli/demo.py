r"""``handctrl demo``: the default scenario end to end.

1. build the scenario (``configs/allegro_sphere.yaml``: the Allegro hand around a 4 cm ball) —
   placement by inverse kinematics, forces planned inside the friction cones, gains selected
   between the Liapunov and the contact-stability bounds;
2. run :class:`~handctrl.controller.HandController` at 1 kHz on a simulated hand: Pinocchio forward
   dynamics of the fingers (ABA), the ball held where it was planned and touching each pad through
   a stiff sticking contact (a 3-D spring-damper whose rest point makes the contact force equal the
   planned force), the fingers starting off the plan;
3. simulate the ball's own response to a disturbance under the planned forces and finger springs
   (:mod:`handctrl.sim`) and compare it with the linear prediction;
4. write an HTML view of the grasp (hand, ball, cones, forces, stiffness axes, the animated
   response) and print where it is.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from handctrl._validation import as_int
from handctrl.cli.output import output_dir
from handctrl.errors import GraspError
from handctrl.files import json_ready, pretty_json

if TYPE_CHECKING:
    from handctrl.scenario import Scenario

__all__ = ["DemoResult", "run_demo"]

CONTACT_STIFFNESS = 5_000.0  # [N/m] the simulated ball's contact spring
CONTACT_DAMPING = 5.0  # [N·s/m]


@dataclass(frozen=True)
class DemoResult:
    """What the demo measured, and where it wrote its outputs."""

    scenario: str
    status: str  # the grasp plan's status
    label: str
    kp: float  # [N/m]
    kv: float  # [N·s/m]
    placement_residual: float  # [m]
    ticks: int
    tick_median_us: float  # controller tick [µs]
    force_error: float  # [N] largest |f_contact − f_d| over the last 100 ticks
    max_deviation: float  # [m] largest fingertip distance from the placement
    final_deviation: float  # [m]
    faults: int
    saturated_ticks: int
    sim_outcome: str  # the object simulation: converged / diverged / ...
    sim_agrees: bool  # with the linear model's verdict (eq. 62)
    sim_slipped: bool
    html: Path
    summary: Path
    seconds: float

    def lines(self) -> list[str]:
        """Human-readable report."""
        return [
            f"scenario {self.scenario}: {self.label}",
            f"  gains: k_p = {self.kp:.4g} N/m, k_v = {self.kv:.4g} N·s/m; placement residual "
            f"{self.placement_residual:.2e} m",
            f"  controller, {self.ticks} ticks at 1 kHz on a simulated hand: median tick "
            f"{self.tick_median_us:.1f} µs, fingertips up to {self.max_deviation * 1e3:.3f} mm "
            f"off ({self.final_deviation * 1e3:.3f} mm at the end), contact-force error "
            f"{self.force_error:.2e} N, faults {self.faults}, saturated ticks "
            f"{self.saturated_ticks}",
            f"  object simulation: {self.sim_outcome} "
            f"({'agrees' if self.sim_agrees else 'DISAGREES'} with the linear model), "
            f"{'a contact slipped' if self.sim_slipped else 'no contact slipped'}",
            f"  view:    {self.html}",
            f"  summary: {self.summary}",
            f"  done in {self.seconds:.1f} s",
        ]


def _closed_loop(scenario: Scenario, ticks: int, dt: float, seed: int) -> dict[str, Any]:
    """Run the scenario's controller for ``ticks`` ticks on the simulated hand (step 2)."""
    import pinocchio as pin

    hand, placement = scenario.hand, scenario.placement
    assert hand is not None and placement is not None  # checked by run_demo
    ctrl = scenario.controller()
    forces_palm = scenario.forces_in_palm
    model, data = hand.model, hand.model.createData()
    anchor = placement.fingertip_positions - forces_palm / CONTACT_STIFFNESS
    rng = np.random.default_rng(seed)
    q = hand.clip(placement.q + 0.005 * rng.standard_normal(hand.nq))
    v = np.zeros(hand.nv)
    times, errors, worst, deviation = [], [], 0.0, 0.0
    for k in range(ticks):
        t0 = time.perf_counter()
        tau = ctrl.step(q, v)
        times.append(time.perf_counter() - t0)
        J = hand.fingertip_jacobians(q)
        x = hand.fingertip_positions(q)
        f_contact = CONTACT_STIFFNESS * (x - anchor) + CONTACT_DAMPING * (J @ v)
        tau_ext = -np.einsum("nav,na->v", J, f_contact)  # the ball pushes back on the pads
        a = pin.aba(model, data, q, v, tau + tau_ext)
        v = v + dt * a
        q = pin.integrate(model, q, dt * v)
        deviation = float(np.linalg.norm(x - placement.fingertip_positions, axis=1).max())
        worst = max(worst, deviation)
        if k >= ticks - 100:
            errors.append(float(np.abs(f_contact - forces_palm).max()))
    status = ctrl.status
    return {
        "tick_median_us": float(np.median(times)) * 1e6,
        "force_error": max(errors),
        "max_deviation": worst,
        "final_deviation": deviation,
        "faults": status.fault_count,
        "saturated_ticks": status.saturation_count,
    }


def run_demo(
    config: str = "allegro_sphere",
    out_dir: str | Path = "handctrl-out",
    *,
    ticks: int = 500,
    seed: int = 0,
) -> DemoResult:
    """Run the demo (module docstring) and write ``<out_dir>/<name>.html`` and ``.json``."""
    from handctrl.scenario import build_scenario
    from handctrl.scenario.view import animate_response
    from handctrl.sim import run_simulation_report

    t_start = time.perf_counter()
    ticks = as_int("ticks", ticks, minimum=1)
    out = output_dir("out_dir", out_dir)
    scenario = build_scenario(config)
    if scenario.hand is None or scenario.placement is None or not scenario.grasp_plan.ok:
        raise GraspError(
            "config",
            "a hand scenario that can be held",
            f"{scenario.name!r} ({scenario.label})",
        )
    loop = _closed_loop(scenario, ticks, 1e-3, seed)
    kp, kv, _ = scenario.controller_gains()
    report = run_simulation_report(scenario.grasp_plan, kp=kp, kv=kv)
    out.mkdir(parents=True, exist_ok=True)
    viewer = scenario.show()
    animate_response(viewer, scenario, report.trajectory)  # at most ~200 frames in the page
    html = viewer.save_html(out / f"{scenario.name}.html")
    viewer.close()
    summary_path = out / f"{scenario.name}.json"
    summary = scenario.summary()
    summary["demo"] = {
        "closed_loop": loop,
        "simulation": {
            "outcome": report.outcome,
            "agrees": report.agrees,
            "verdict": report.verdict,
            "max_deviation_m": report.max_deviation,
            "final_deviation_m": report.final_deviation,
            "slipped_contacts": list(report.slipped_contacts),
            "realtime_factor": report.realtime_factor,
        },
    }
    summary_path.write_text(pretty_json(json_ready(summary)) + "\n", encoding="utf-8")
    return DemoResult(
        scenario=scenario.name,
        status=scenario.status,
        label=scenario.label,
        kp=kp,
        kv=kv,
        placement_residual=float(scenario.placement.max_residual),
        ticks=ticks,
        sim_outcome=report.outcome,
        sim_agrees=report.agrees,
        sim_slipped=report.first_slip is not None,
        html=html.resolve(),
        summary=summary_path.resolve(),
        seconds=time.perf_counter() - t_start,
        **loop,
    )
