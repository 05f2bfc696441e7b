"""``handctrl bench``: the speed budgets of issue 11, measured on this machine.

Each row is a median against its budget; where the budget is a ratio to an anchor (the
controller tick against the bare Pinocchio calls it makes, the MuJoCo loop against real time,
two processes against one) the anchor is measured in the same run; the two-core ratio has the
machine's own beside it (a pure loop on the same pool, rounds taken in turn: a shared host
gives less than 2×). The scripts in
``benchmarks/`` go further (side-by-side comparisons with cvxpy + Clarabel, scaling tables,
memory); this is the quick self-check a user runs after installing. Absolute times depend on
the machine and its load: read the ratios.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["SECTIONS", "BenchResult", "median_time", "run_benchmarks"]


@dataclass(frozen=True)
class BenchResult:
    """One measured median against its budget."""

    name: str
    value: float
    unit: str
    budget: str
    ok: bool


def median_time(fn: Callable[[], object], repeat: int) -> float:
    """Median wall time [s] of ``repeat`` calls of ``fn`` (after one warm-up call)."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _analysis(reps: int, quick: bool) -> list[BenchResult]:
    """L-S-V of 100 000 contacts, and batch screening of 4-contact grasps."""
    from handctrl.theory import analyze_batch, analyze_stability, lsv

    rng = np.random.default_rng(0)
    p, f = rng.normal(size=(100_000, 3)), rng.normal(size=(100_000, 3))
    t_lsv = median_time(lambda: lsv(p, f), reps)
    t_an = median_time(lambda: analyze_stability(p, f), reps)
    B = 200_000 if quick else 1_000_000
    batch = (rng.normal(size=(B, 4, 3)), rng.normal(size=(B, 4, 3)))
    t_b = median_time(lambda: analyze_batch(*batch, eigenvalues=False), max(3, reps // 3))
    return [
        BenchResult("lsv, n = 100 000", t_lsv * 1e3, "ms", "< 50 ms", t_lsv < 0.05),
        BenchResult("analyze_stability, n = 100 000", t_an * 1e3, "ms", "< 50 ms", t_an < 0.05),
        BenchResult(
            "batch screening, 4 contacts", B / t_b / 1e6, "M grasps/s", ">= 1", B / t_b >= 1e6
        ),
    ]


def _planning(reps: int) -> list[BenchResult]:
    """Issue 11's planner rows (cold and warm plans, growth in n) and the gain bounds."""
    from handctrl.cases import paper_sphere, plate_pinch, random_grasps
    from handctrl.gains import gain_bounds
    from handctrl.planning import ForcePlanner, plan_forces

    grasps = random_grasps(1, 200, 4, kind="tripod", mu=0.8, mass=0.2)
    fresh = iter(grasps * 2)
    t_cold = median_time(lambda: plan_forces(next(fresh)), 150)
    g = plate_pinch()
    planner = ForcePlanner(g)
    ws = [g.wrench * (1.0 + 0.1 * np.sin(0.7 * k)) for k in range(300)]
    it = iter(ws * 2)
    t_plan = median_time(lambda: planner.solve(wrench=next(it)), 250)
    warm = {}
    for n in (4, 32):
        gn = plate_pinch(n)
        pn = ForcePlanner(gn)
        wn = iter([gn.wrench * (1.0 + 0.1 * np.sin(0.7 * k)) for k in range(200)])

        def replan(pn: ForcePlanner = pn, wn: Any = wn) -> object:
            return pn.solve(wrench=next(wn))

        warm[n] = median_time(replan, 150)
    growth = warm[32] / warm[4]
    c = paper_sphere(0.6, fn=1.0, ft=0.1)
    grasp = c.grasp(0.2, f_min=0.0)
    t_tr = median_time(lambda: gain_bounds(grasp, c.forces, disturbance=0.01), 5 * reps)
    t_rot = median_time(lambda: gain_bounds(grasp, c.forces, disturbance=0.005, rotation=0.1), reps)
    return [
        BenchResult(
            "plan_forces, new 4-contact grasp", t_cold * 1e6, "µs", "<= 100 µs", t_cold <= 100e-6
        ),
        BenchResult(
            "plan_forces warm re-plan, 4 contacts", t_plan * 1e6, "µs", "<= 40 µs", t_plan <= 40e-6
        ),
        BenchResult("warm re-plan growth, n = 4 → 32", growth, "×", "<= 2.5×", growth <= 2.5),
        BenchResult(
            "gain_bounds, translations, 4 contacts", t_tr * 1e6, "µs", "<= 60 µs", t_tr <= 60e-6
        ),
        BenchResult(
            "gain_bounds, with rotations, 4 contacts", t_rot * 1e3, "ms", "<= 2 ms", t_rot <= 2e-3
        ),
        _gain_batch(),
    ]


def _gain_batch() -> BenchResult:
    """gain_bounds_batch over 100 000 4-contact grasps (the paper's sphere at random ψ)."""
    from handctrl.cases import paper_sphere
    from handctrl.gains import gain_bounds_batch

    rng = np.random.default_rng(3)
    cases = [paper_sphere(psi, fn=1.0, ft=0.1) for psi in rng.uniform(0.3, 1.2, 64)]
    B = 100_000
    pick = rng.integers(0, len(cases), B)
    points = np.stack([cases[k].points for k in pick])
    normals = np.stack([cases[k].normals for k in pick])
    forces = np.stack([cases[k].forces for k in pick])
    t = median_time(lambda: gain_bounds_batch(points, normals, forces, 0.2, disturbance=0.01), 3)
    rate = B / t
    return BenchResult("gain_bounds_batch, 4 contacts", rate, "grasps/s", ">= 200 000", rate >= 2e5)


def _loop(n: int) -> float:
    """A pure-Python loop of n steps: the two-core anchor (no data, no I/O, no shared state)."""
    total = 0.0
    for i in range(n):
        total += i * 0.5
    return total


def _batches(quick: bool) -> list[BenchResult]:
    """plan_batch on one and two processes (random 4-contact tripods; medians of 3 rounds)."""
    from handctrl.cases import random_grasps
    from handctrl.planning import plan_batch

    count = 5000 if quick else 20_000
    gs = random_grasps(0, count, 4, kind="tripod", mu=0.8, mass=0.2)
    points = np.stack([g.points for g in gs])
    normals = np.stack([g.normals for g in gs])
    wrench = np.stack([g.wrench for g in gs])
    # the workers started first (imports, the compiled kernel's load: once per process, kept
    # between calls), as they are for every call after the first on a dataset
    plan_batch(points[:64], normals[:64], 0.8, wrench[:64], f_max=20.0, workers=2)
    from handctrl.planning.engines import run_chunks

    steps = 300_000 if quick else 3_000_000  # the anchor's ~0.1 / 1 s per round on one core
    times: dict[int, list[float]] = {1: [], 2: []}
    loops: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(3):  # rounds taken in turn, medians: a shared machine's bursts hit both
        for workers in (1, 2):
            t0 = time.perf_counter()
            plan_batch(points, normals, 0.8, wrench, f_max=20.0, workers=workers)
            times[workers].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        _loop(2 * steps)
        loops[1].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        run_chunks(_loop, [(steps,), (steps,)], [1, 1], workers=2)  # plan_batch's own pool
        loops[2].append(time.perf_counter() - t0)
    rates = {w: count / float(np.median(t)) for w, t in times.items()}
    scaling = rates[2] / rates[1]
    anchor = float(np.median(loops[1]) / np.median(loops[2]))
    return [
        BenchResult(
            "plan_batch, 4 contacts, 1 core",
            rates[1],
            "grasps/s",
            ">= 10 000",
            rates[1] >= 10_000,
        ),
        BenchResult("plan_batch, 2 cores vs 1", scaling, "×", ">= 1.8×", scaling >= 1.8),
        BenchResult("anchor: a pure loop, 2 processes vs 1", anchor, "×", "(the machine)", True),
    ]


def _controller(reps: int) -> list[BenchResult]:
    """HandController.step on the Allegro hand (16 joints), null-space term included, against
    the three bare Pinocchio calls a tick makes (computeJointJacobians, updateFramePlacements,
    computeGeneralizedGravity) timed in the same run.
    """
    import pinocchio as pin

    from handctrl.control import HandController
    from handctrl.hand import Hand

    hand = Hand.allegro()
    q = np.array(hand.q_pregrasp)
    x = hand.fingertip_positions(q)
    grip = x.mean(axis=0) - x
    ctrl = HandController(
        hand,
        x,
        2.0 * grip / np.linalg.norm(grip, axis=1, keepdims=True),
        kp=500.0,
        kv=2.0,
        null_kp=0.05,
        null_kv=0.002,
        q_target=q,
    )
    dq = np.zeros(hand.nv)
    tau = np.empty(hand.nv)
    model, data = hand.model, hand.model.createData()

    def ticks() -> None:
        for _ in range(200):
            ctrl.step(q, dq, tau)

    def bare() -> None:
        for _ in range(200):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            pin.computeGeneralizedGravity(model, data, q)

    t, t_bare = [], []
    for _ in range(reps * 4):  # interleaved: both see the same load
        t.append(median_time(ticks, 1) / 200)
        t_bare.append(median_time(bare, 1) / 200)
    step, anchor = float(np.median(t)), float(np.median(t_bare))
    return [
        BenchResult("HandController.step, Allegro", step * 1e6, "µs", "<= 20 µs", step <= 20e-6),
        BenchResult(
            "HandController.step vs bare Pinocchio", step / anchor, "×", "<= 3×", step <= 3 * anchor
        ),
    ]


def _simulation(quick: bool) -> list[BenchResult]:
    """The object simulator at dt = 1 ms against real time: the compiled kernel (extra
    ``fast``; budget 100×) and the pure-Python integrator it falls back to (budget: real time).
    """
    from handctrl.cases import paper_sphere
    from handctrl.sim import Disturbance, simulate
    from handctrl.sim.compiled import available

    c = paper_sphere(0.6, fn=1.0, ft=0.1)
    sph = c.grasp(0.2, f_min=0.0, mass=0.2, inertia=1e-4 * np.eye(3))
    duration = 1.0 if quick else 5.0
    kick = Disturbance(translation=np.array([1e-3, 0.0, 0.0]))

    def factor(backend: str) -> float:
        def run() -> object:
            return simulate(
                sph, kick, duration, 1e-3, forces=c.forces, kp=15.0, kv=1.0, backend=backend
            )

        return duration / median_time(run, 3)  # after a warm-up run (the kernel loads)

    out = []
    if available():
        fast = factor("compiled")
        out.append(
            BenchResult(
                "handctrl.sim compiled, dt = 1 ms", fast, "× real time", ">= 100×", fast >= 100
            )
        )
    slow = factor("python")
    out.append(
        BenchResult("handctrl.sim pure Python, dt = 1 ms", slow, "× real time", ">= 1×", slow >= 1)
    )
    return out


def _mujoco(quick: bool) -> list[BenchResult]:
    """The MuJoCo closed loop of allegro_sphere against real time (when the extra 'sim' is
    installed; otherwise no row).
    """
    from importlib.util import find_spec

    if find_spec("mujoco") is None:
        return []
    from handctrl.scenario import build_scenario
    from handctrl.scenario.mujoco import run_scenario

    scenario = build_scenario("allegro_sphere")
    duration = 1.0 if quick else 3.0
    run_scenario(scenario, duration=0.6)  # warm-up: the scene compiles
    factors = [run_scenario(scenario, duration=duration).real_time_factor for _ in range(3)]
    factor = float(np.median(factors))
    ratio = _mujoco_over_bare(1000 if quick else 2000, 3 if quick else 5)
    return [
        BenchResult(
            "MuJoCo closed loop, allegro_sphere", factor, "× real time", ">= 15×", factor >= 15
        ),
        BenchResult("MuJoCo closed loop vs bare mj_step", ratio, "×", "<= 1.5×", ratio <= 1.5),
    ]


def _mujoco_over_bare(ticks: int, repeats: int) -> float:
    """The closed loop (the 4 cm, 200 g ball, palm up, run_mujoco's default scene and
    controller) over a bare ``mj_step`` replay of its own controls in the same scene: the median
    of the per-run ratios of ``repeats`` interleaved runs of ``ticks`` ticks.
    """
    import mujoco

    from handctrl.control import HandController
    from handctrl.hand import Hand
    from handctrl.shapes import Sphere
    from handctrl.sim.mujoco import (
        MujocoOptions,
        build_scene,
        control_loop,
        palm_gravity,
        prepare_grasp,
    )

    hand, ball, opt = Hand.allegro(), Sphere.with_mass(0.04, 0.2), MujocoOptions()
    placement, plan = prepare_grasp(hand, ball, palm="up")
    hand.gravity = palm_gravity("up")
    scene = build_scene(hand, ball, placement, gravity=hand.gravity)

    def controller() -> HandController:
        return HandController.from_plan(
            hand, plan, placement, control_point=opt.control_point, kp=plan.kp, kv=plan.kv,
            null_kp=opt.null_kp, null_kv=opt.null_kv, mode=opt.mode,
        )  # fmt: skip

    ctrl, data, tau = controller(), scene.make_data(), np.zeros(scene.hand.nv)
    controls = np.zeros((ticks, scene.model.nu))
    for k in range(ticks):  # the run's controls, generated as the loop calls the controller
        ctrl.step(data.qpos[scene.qpos_index], data.qvel[scene.qvel_index], tau)
        data.ctrl[scene.actuator_index] = tau
        controls[k] = data.ctrl
        mujoco.mj_step(scene.model, data)
    ratios = []
    for _ in range(repeats):
        data = scene.make_data()
        t0 = time.perf_counter()
        for k in range(ticks):
            data.ctrl[:] = controls[k]
            mujoco.mj_step(scene.model, data)
        bare = time.perf_counter() - t0
        run = control_loop(scene, controller(), ticks * scene.timestep, None)
        ratios.append(run.wall_time / bare)
    return float(np.median(ratios))


def run_benchmarks(
    *,
    quick: bool = False,
    progress: bool = True,
    sections: Sequence[tuple[str, Callable[[int, bool], list[BenchResult]]]] | None = None,
) -> list[BenchResult]:
    """Measure every budget; ``quick`` uses smaller sizes and fewer repetitions.

    ``progress`` says on stderr which section is being measured (the numbers are printed once,
    by the caller, when all are done). ``sections`` replaces :data:`SECTIONS`: (name,
    function of (repetitions, quick) returning results).
    """
    reps = 5 if quick else 15
    out: list[BenchResult] = []
    todo = SECTIONS if sections is None else sections
    for k, (name, measure) in enumerate(todo, 1):
        if progress:
            print(f"measuring {name} ({k}/{len(todo)}) ...", file=sys.stderr, flush=True)
        out.extend(measure(reps, quick))
    return out


#: The sections of ``handctrl bench``: (name, function of (repetitions, quick)).
SECTIONS: tuple[tuple[str, Callable[[int, bool], list[BenchResult]]], ...] = (
    ("stability analysis", _analysis),
    ("planning and gains", lambda reps, quick: _planning(reps)),
    ("batches", lambda reps, quick: _batches(quick)),
    ("controller", lambda reps, quick: _controller(reps)),
    ("object simulation", lambda reps, quick: _simulation(quick)),
    ("MuJoCo closed loop", lambda reps, quick: _mujoco(quick)),
)
