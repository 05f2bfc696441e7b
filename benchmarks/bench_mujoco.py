"""MuJoCo: the Allegro hand holding a 4 cm, 200 g ball (and a 6 cm box) with HandController at 1 kHz.

Prints (one run, deterministic within mujoco 4.0.1):

1. holding for 3 s in several palm orientations, planned forces and selected gains, control at the
   pad centres (the hand as shipped) and at the contact points;
2. speed: the loop against the bare mj_step replay of its own controls (one scene, interleaved
   runs, medians of the per-run ratios; the replay is checked to reproduce the loop's object path
   to the bit): the loop as it runs, its NumPy path (backend='numpy'), the loop of before issue 11;
   the controller tick;
3. the k_p sweep across the Liapunov lower bound, for the paper's contact model (sticky point
   contacts, springs at the contact points) and for MuJoCo's friction contacts;
4. pushes with k_p inside the window and far above the contact-stability upper bound.

Run:  python benchmarks/bench_mujoco.py [--quick]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: make the repository root importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.mujoco_experiments import kp_sweep, push_study
from handctrl.hand import Hand
from handctrl.shapes import Box, Sphere
from handctrl.sim.mujoco import (
    build_scene,
    palm_gravity,
    prepare_grasp,
    require_mujoco,
    run_mujoco,
)

BALL = Sphere.with_mass(0.04, 0.2)
BOX = Box.with_mass((0.06, 0.06, 0.06), 0.2)


def holding(hand: Hand, palms: tuple[str, ...], duration: float) -> None:
    print(
        f"== holding for {duration:g} s: planned forces (2 N grip), selected gains (0.5 mm window)"
    )
    print(
        "  object  palm          control  kp [N/m]  kv     max drift  drift>0.5s  max rot  "
        "max |τ|/τmax  saturated  max cone use            RTF"
    )
    for shape, name in ((BALL, "ball"), (BOX, "box")):
        for palm in palms if shape is BALL else ("up", "down"):
            placement, plan = prepare_grasp(hand, shape, palm=palm)
            if not plan.ok:
                print(f"  {name:6s}  {palm:12s}  no gains: {plan.message}")
                continue
            for point in ("pad", "contact"):
                r = run_mujoco(
                    hand,
                    placement,
                    plan,
                    shape=shape,
                    duration=duration,
                    palm=palm,
                    control_point=point,
                )
                cone = np.array2string(r.max_cone_ratio, precision=2)
                print(
                    f"  {name:6s}  {palm:12s}  {point:7s}  {plan.kp:8.1f}  {plan.kv:5.2f}  "
                    f"{r.max_drift * 1e3:6.3f} mm  {r.drift_after * 1e3:7.3f} mm  "
                    f"{np.degrees(r.max_rotation):5.2f}°  {r.torque_ratio.max():12.2f}  "
                    f"{r.saturation_count:9d}  {cone:22s}  {r.real_time_factor:5.1f}×"
                )


def _legacy_read(scene, data, force, ratio, slip) -> None:  # type: ignore[no-untyped-def]
    """The contact monitor before issue 11 (a Python loop over the contacts, per tick)."""
    force[:] = 0.0
    ratio[:] = 0.0
    slip[:] = 0.0
    obj = scene.object_geom
    pad_of = {g: i for i, g in enumerate(scene.pad_geoms)}
    for k in range(data.ncon):
        c = data.contact[k]
        g1, g2 = int(c.geom[0]), int(c.geom[1])
        other, sign = (g1, 1.0) if g2 == obj else (g2, -1.0) if g1 == obj else (-1, 0.0)
        i = pad_of.get(other, -1)
        adr = int(c.efc_address)
        if i < 0 or adr < 0:
            continue
        f = data.efc_force[adr : adr + 3]
        force[i] += sign * (c.frame.reshape(3, 3).T @ f)
        if f[0] > 1e-12:
            ratio[i] = max(ratio[i], float(np.hypot(f[1], f[2]) / (c.friction[0] * f[0])))
        slip[i] = max(slip[i], float(np.hypot(data.efc_vel[adr + 1], data.efc_vel[adr + 2])))


def _legacy_loop(scene, ctrl, ticks: int) -> float:  # type: ignore[no-untyped-def]
    """Wall time [s] of the loop of before issue 11 (per-tick monitor and torque ratio)."""
    mujoco = require_mujoco()
    model, data = scene.model, scene.make_data()
    n, ob, oq = scene.hand.n, scene.object_body, scene.object_qpos
    qi, vi, ai = scene.qpos_index, scene.qvel_index, scene.actuator_index
    pos, quat = np.zeros((ticks, 3)), np.zeros((ticks, 4))
    force, ratio, slip = np.zeros((ticks, n, 3)), np.zeros((ticks, n)), np.zeros((ticks, n))
    torque, tau = np.zeros(ticks), np.zeros(scene.hand.nv)
    limits = scene.torque_limits
    t0 = time.perf_counter()
    for k in range(ticks):
        ctrl.step(data.qpos[qi], data.qvel[vi], out=tau)
        data.ctrl[ai] = tau
        mujoco.mj_step(model, data)
        pos[k] = data.xpos[ob]
        quat[k] = data.qpos[oq + 3 : oq + 7]
        _legacy_read(scene, data, force[k], ratio[k], slip[k])
        torque[k] = np.max(np.abs(tau) / limits)
    return time.perf_counter() - t0


def _replay(scene, controls: np.ndarray) -> tuple[float, np.ndarray]:  # type: ignore[no-untyped-def]
    """The bare anchor: the run's controls through mj_step alone (wall time [s], object path)."""
    mujoco = require_mujoco()
    model, data = scene.model, scene.make_data()
    ob, ctrl, step = scene.object_body, data.ctrl, mujoco.mj_step
    path = np.zeros((len(controls), 3))
    t0 = time.perf_counter()
    for k in range(len(controls)):
        ctrl[:] = controls[k]
        step(model, data)
    wall = time.perf_counter() - t0
    data = scene.make_data()  # again, untimed: where the object went
    for k in range(len(controls)):
        data.ctrl[:] = controls[k]
        mujoco.mj_step(model, data)
        path[k] = data.xpos[ob]
    return wall, path


def speed(hand: Hand, repeats: int) -> dict[str, float]:
    """The closed loop against a bare mj_step replay of its own controls, in one scene and one
    run, interleaved: the loop as it runs (compiled copies), its NumPy path, the loop of before
    issue 11 (issue 11: >= 15x real time, <= 1.5x the bare replay).
    """
    from handctrl.sim.mujoco import MujocoOptions, control_loop
    from handctrl.sim.mujoco.run import _controller

    mujoco = require_mujoco()
    placement, plan = prepare_grasp(hand, BALL, palm="up")
    ticks = 3000
    g = palm_gravity("up")
    scene = build_scene(hand, BALL, placement, gravity=g)  # run_mujoco's scene, default options
    old_gravity = hand.gravity

    def controller():  # type: ignore[no-untyped-def]
        return _controller(hand, placement, plan, MujocoOptions(), g, plan.kp, plan.kv)

    # the controls of the run: the closed loop once, untimed, calling the controller as the loop
    # does (into a bound buffer: its first tick is the NumPy path's, which binds it)
    ctrl, data, tau = controller(), scene.make_data(), np.zeros(scene.hand.nv)
    controls = np.zeros((ticks, scene.model.nu))
    for k in range(ticks):
        ctrl.step(data.qpos[scene.qpos_index], data.qvel[scene.qvel_index], tau)
        data.ctrl[scene.actuator_index] = tau
        controls[k] = data.ctrl
        mujoco.mj_step(scene.model, data)
    times: dict[str, list[float]] = {"bare": [], "new": [], "numpy": [], "old": [], "tick": []}
    ratios: dict[str, list[float]] = {"new": [], "numpy": [], "old": []}
    same = True
    for _ in range(repeats):
        bare, path = _replay(scene, controls)
        r = control_loop(scene, controller(), ticks * scene.timestep, None)
        same = same and bool(np.array_equal(path, r.position))  # the replay is the same run
        n = control_loop(scene, controller(), ticks * scene.timestep, None, backend="numpy")
        o = _legacy_loop(scene, controller(), ticks)
        for key, wall in (("bare", bare), ("new", r.wall_time), ("numpy", n.wall_time)):
            times[key].append(wall / ticks)
        times["old"].append(o / ticks)
        times["tick"].append(r.controller_time / ticks)
        for key in ratios:
            ratios[key].append(times[key][-1] / times["bare"][-1])
    hand.gravity = old_gravity
    m = {k: float(np.median(v)) for k, v in times.items()}
    q = {k: float(np.median(v)) for k, v in ratios.items()}
    print(f"== speed (medians of {repeats} interleaved runs of 3 s at 1 kHz, one scene, one run)")
    print(f"  the replay reproduces the closed loop's object path to the bit: {same}")
    print(f"  {'':40s} {'µs/tick':>8s} {'real time':>10s} {'/ bare':>7s}")
    for label, key in (("bare mj_step replay of the run's controls", "bare"),
                       ("loop before issue 11 (per-tick monitor)", "old"),
                       ("loop, NumPy copies (backend='numpy')", "numpy"),
                       ("loop as it runs (compiled copies)", "new")):  # fmt: skip
        ratio = f"{q[key]:6.2f}x" if key in q else f"{1.0:6.2f}x"
        print(f"  {label:40s} {m[key] * 1e6:8.1f} {1e-3 / m[key]:9.1f}x {ratio}")
    print(
        f"  of which HandController.step {m['tick'] * 1e6:.1f} µs; the loop without it "
        f"{(m['new'] - m['tick']) / m['bare']:.2f}x bare (budgets: >= 15x real time, <= 1.5x "
        "bare; ratios are medians of the per-run ratios)"
    )
    return m | {f"{k}/bare": v for k, v in q.items()}


def sweeps(hand: Hand, duration: float, quick: bool) -> None:
    placement, plan = prepare_grasp(hand, BALL, palm="up")
    mults = (0.0, 0.5, 1.0, 2.0, 10.0) if quick else (0.0, 0.5, 0.8, 0.95, 1.05, 1.2, 2.0, 10.0)
    print(f"== k_p sweep across the lower bound, palm up, {duration:g} s each")
    for contact, point in (("sticky", "contact"), ("friction", "pad"), ("friction", "contact")):
        s = kp_sweep(
            hand,
            BALL,
            placement,
            plan,
            multipliers=mults,
            contact=contact,
            control_point=point,
            duration=duration,
        )
        print(s.table())


def pushes(hand: Hand) -> None:
    placement, plan = prepare_grasp(hand, BALL, palm="up")
    lower, upper, rows = push_study(hand, BALL, placement, plan, disturbance=1e-3)
    print(
        f"== pushes (8 N or 16 N for 5 ms along +y at t = 0.5 s), friction contacts, control at "
        f"the contact points; window for a 1 mm disturbance: ({lower:.4g}, {upper:.4g}) N/m"
    )
    print(
        "  gain          kp [N/m]  kv      impulse    limit worst / along push  peak disp.  "
        "back to    recovery  max cone  1st slip  1st sat.  dropped  bound says"
    )
    for r in rows:
        says = (
            "slip"
            if r.predicted_slip
            else ("slip possible" if r.peak_displacement > r.predicted_limit else "no slip")
        )
        print(
            f"  {r.label:12s}  {r.kp:8.1f}  {r.kv:6.2f}  {r.impulse:.3f} N·s  "
            f"{r.predicted_limit * 1e3:6.3f} / {r.predicted_limit_along_push * 1e3:6.3f} mm   "
            f"{r.peak_displacement * 1e3:8.3f} mm  {r.residual * 1e3:6.3f} mm  "
            f"{r.recovery_time:6.3f} s  {r.max_cone_ratio:8.4f}  {r.first_slip:6.3f} s  "
            f"{r.first_saturation:6.3f} s  {r.dropped!s:7s}  {says}"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer orientations and gains")
    args = parser.parse_args(argv)
    hand = Hand.allegro()
    palms = (
        ("up", "down")
        if args.quick
        else ("up", "down", "side", "side_flipped", "fingers_up", "fingers_down")
    )
    t0 = time.perf_counter()
    holding(hand, palms, 3.0)
    speed(hand, 3 if args.quick else 5)
    sweeps(hand, 3.0, args.quick)
    pushes(hand)
    print(f"(total {time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
