"""Save a plan and load it in the control process: plan offline, run the loop elsewhere.

The planning process builds the ``allegro_sphere`` scenario and writes the grasp plan (object
frame: forces, L-S-V, the gain window) and the controller settings (palm frame: fingertip
targets, forces R f_i, gains, posture) as JSON. The control process needs neither the planner
nor the scenario: it loads the settings (re-validated, digest-checked), builds the
HandController for its hand and runs its loop. Loading the plan re-checks it from scratch
(equilibrium, true cones, L-S-V, the window re-computed).

Run:  python examples/save_and_load_plan.py [--out handctrl-out] [--ticks 1000]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import handctrl as hc


def plan_offline(out: Path) -> tuple[Path, Path]:
    """The planning process: scenario -> plan file and controller file."""
    scenario = hc.build_scenario("allegro_sphere")
    plan_file = scenario.grasp_plan.save(out / "allegro_sphere.plan.json")
    settings_file = scenario.controller_settings().save(out / "allegro_sphere.controller.json")
    print(f"planned {scenario.label}: wrote {plan_file} and {settings_file}")
    return plan_file, settings_file


def control_loop(plan_file: Path, settings_file: Path, ticks: int) -> hc.HandController:
    """The control process: load, build the controller for this hand, run the loop."""
    from handctrl.scenario.control import settings_controller

    plan = hc.GraspPlan.load(plan_file)  # re-checked on load
    settings = hc.ControllerSettings.load(settings_file)  # palm frame, checked digest
    print(f"loaded {plan.label}; k_p = {plan.kp:.4g} N/m")
    hand = hc.Hand.allegro()
    controller = settings_controller(hand, settings)
    rng = np.random.default_rng(1)
    q0 = settings.q_target
    for _ in range(ticks):
        q = q0 + rng.normal(scale=1e-3, size=hand.nq)
        controller.step(q, np.zeros(hand.nv))
    print(controller.status)
    return controller


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="handctrl-out")
    parser.add_argument("--ticks", type=int, default=1000)
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    controller = control_loop(*plan_offline(out), args.ticks)
    return 0 if controller.status.fault_count == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
