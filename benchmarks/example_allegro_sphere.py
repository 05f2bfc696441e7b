"""Example: the Allegro hand around a 4 cm ball — placement, force plan, gains, control ticks.

The pipeline a user runs (and ``handctrl demo`` can call through :func:`run`):

1. place the fingertips on the ball (:func:`handctrl.placement.default_placement`);
2. plan stable-as-possible contact forces inside the friction cones (``plan_forces``);
3. choose the fingertip stiffness between the Liapunov and the contact-stability bounds
   (``gain_bounds``, isotropic k_p for a 1 mm disturbance);
4. run :class:`~handctrl.controller.HandController` for a few hundred 1 kHz ticks on a simulated
   hand state: Pinocchio forward dynamics of the fingers, the ball held fixed and touching each
   pad through a stiff sticking contact (a 3-D spring-damper at the planned contact point).

Run:  python benchmarks/example_allegro_sphere.py [--ticks 500]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from handctrl.controller import HandController
from handctrl.gains import gain_bounds
from handctrl.hand import Hand
from handctrl.placement import default_placement
from handctrl.planner import plan_forces
from handctrl.shapes import Sphere

CONTACT_STIFFNESS = 5_000.0  # [N/m] the simulated ball's contact spring
CONTACT_DAMPING = 5.0  # [N·s/m]


@dataclass(frozen=True)
class ExampleResult:
    """What :func:`run` reports."""

    max_residual: float  # [m] placement error
    plan_status: str  # the force plan's verdict
    kp: float  # [N/m] selected fingertip stiffness
    kv: float  # [N·s/m]
    force_error: float  # [N] largest |f_contact − f_d| over the last 100 ticks
    max_deviation: float  # [m] largest fingertip distance from the placement (the transient)
    final_deviation: float  # [m] at the last tick
    tick_median_us: float  # median controller tick [µs]
    faults: int
    saturated_ticks: int


def run(
    ticks: int = 500, dt: float = 1e-3, disturbance: float = 5e-4, seed: int = 0
) -> ExampleResult:
    """The pipeline of the module docstring; the simulated hand starts 5 mrad off the plan."""
    hand = Hand.allegro()
    ball = Sphere.with_mass(0.04, 0.2)
    placement = default_placement(hand, ball, mu=1.0, f_max=5.0)
    plan = plan_forces(placement.grasp, reference=2.0)  # ~2 N grip per finger
    R = placement.transform_object_to_palm[:3, :3]
    gains = gain_bounds(placement.grasp, plan.forces, disturbance=disturbance)
    if not gains.feasible:  # no compatible gain for this disturbance: stabilise anyway
        print(f"gain window empty: {gains.message}")
    kp = float(gains.kp) if gains.feasible else 1.5 * float(gains.lower)
    kv = float(gains.kv) if np.isfinite(gains.kv) else 2.0
    forces_palm = plan.forces @ R.T
    ctrl = HandController(
        hand,
        placement.fingertip_positions,
        forces_palm,
        kp=kp,
        kv=kv,
        null_kp=0.05,
        null_kv=0.002,
        q_target=placement.q,
    )
    # -- the simulated hand: pads pressed into the ball by the planned forces ----------------
    model, data = hand.model, hand.model.createData()
    # each pad sticks to the ball through a spring whose rest point makes f_contact = f_d there
    anchor = placement.fingertip_positions - forces_palm / CONTACT_STIFFNESS
    rng = np.random.default_rng(seed)
    q, v = hand.clip(placement.q + 0.005 * rng.standard_normal(hand.nq)), np.zeros(hand.nv)
    times, errors, drift, deviation = [], [], 0.0, 0.0
    for k in range(ticks):
        t0 = time.perf_counter()
        tau = ctrl.step(q, v)
        times.append(time.perf_counter() - t0)
        J = hand.fingertip_jacobians(q)
        x = hand.fingertip_positions(q)
        xdot = J @ v
        f_contact = CONTACT_STIFFNESS * (x - anchor) + CONTACT_DAMPING * xdot  # pad on ball
        tau_ext = -np.einsum("nav,na->v", J, f_contact)  # the ball pushes back on the fingers
        a = pin.aba(model, data, q, v, tau + tau_ext)
        v = v + dt * a
        q = pin.integrate(model, q, dt * v)
        deviation = float(np.linalg.norm(x - placement.fingertip_positions, axis=1).max())
        drift = max(drift, deviation)
        if k >= ticks - 100:
            errors.append(float(np.abs(f_contact - forces_palm).max()))
    status = ctrl.status
    return ExampleResult(
        placement.max_residual,
        plan.status,
        kp,
        kv,
        max(errors),
        drift,
        deviation,
        float(np.median(times)) * 1e6,
        status.fault_count,
        status.saturation_count,
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=500)
    args = parser.parse_args(argv)
    r = run(args.ticks)
    print(
        f"placement residual {r.max_residual:.2e} m; force plan: {r.plan_status}; "
        f"k_p = {r.kp:.1f} N/m, k_v = {r.kv:.3g} N·s/m"
    )
    print(
        f"{args.ticks} ticks at 1 kHz from a 5 mrad perturbation: fingertips up to "
        f"{r.max_deviation * 1e3:.3f} mm off, {r.final_deviation * 1e3:.2e} mm at the end; "
        f"contact force error {r.force_error:.2e} N (last 100 ticks); faults {r.faults}, "
        f"saturated ticks {r.saturated_ticks}"
    )
    print(f"controller tick: median {r.tick_median_us:.1f} µs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
