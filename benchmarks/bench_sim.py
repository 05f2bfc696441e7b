"""Speed of handctrl.sim: simulated seconds per wall second at dt = 1 ms (budget: >= 100x).

Run: ``python benchmarks/bench_sim.py [--repeats 7] [--duration 10] [--predictions]``. Prints, for
both integrator backends side by side in one run (``python``: the pure-Python RKMK4, the path of
before issue 11; ``compiled``: the Numba kernel of handctrl.sim.compiled, compiled before timing),
the median (and range) of the real-time factor over the repeats for 4-contact grasps with scalar
and matrix gains, a 16-contact grasp, the ratio compiled/python, and the time of the integrator
alone. ``--predictions`` adds the prediction-vs-simulation table (a few minutes).
"""

from __future__ import annotations

import argparse
import functools
import statistics
import time
from collections.abc import Callable

import numpy as np

import handctrl as hc
from handctrl.gains import gain_bounds, suggest_damping
from handctrl.shapes import Box, Sphere, SuperEllipse
from handctrl.sim import (
    Disturbance,
    ObjectModel,
    Trajectory,
    contact_forces,
    integrate,
    linear_model,
    resolve_inputs,
    simulate,
    worst_translation,
)
from handctrl.theory import rotation_matrix, stiffness_tensor


def paper_sphere(psi: float = np.pi / 6, ft: float = 0.5) -> tuple[hc.Grasp, np.ndarray]:
    c = SuperEllipse(0.1, 0.1, 2).contacts(psi, fn=5.0, ft=ft)
    ball = Sphere.with_mass(0.1, 1.0)
    assert c.forces is not None
    return hc.Grasp(c.points, c.normals, 0.2, mass=ball.mass, inertia=ball.inertia), c.forces


def ball_with_gravity(n: int) -> tuple[hc.Grasp, np.ndarray, float, float]:
    """A ball under gravity, forces planned with a 20 % friction reserve, the selected gains."""
    rng = np.random.default_rng(n)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    ball = Sphere.with_mass(0.05, 0.3)
    g = hc.Grasp.with_gravity(0.05 * d, -d, 0.6, ball.mass, inertia=ball.inertia, f_max=20.0)
    f = hc.plan_forces(g.replace(mu=0.8 * g.mu), reference=2.0).forces
    gb = gain_bounds(g, f, disturbance=1e-3)
    assert gb.feasible, gb.message
    return g, f, gb.kp, gb.kv


def _fibonacci(n: int) -> np.ndarray:
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    r = np.sqrt(1 - z * z)
    phi = np.pi * (1 + 5**0.5) * k
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def median_factor(run: Callable[[], object], duration: float, repeats: int) -> list[float]:
    run()  # warm-up
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        out.append(duration / (time.perf_counter() - t0))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    ap.add_argument(
        "--predictions",
        action="store_true",
        help="also print the prediction-vs-simulation table (slow)",
    )
    args = ap.parse_args()
    T, reps, dt = args.duration, args.repeats, 1e-3
    d = Disturbance(
        translation=np.array([1e-3, -5e-4, 2e-4]), rotation=np.array([0.02, -0.01, 0.03])
    )
    g, f = paper_sphere()
    kp = 1.5 * gain_bounds(g, f, disturbance=1e-3).lower
    g4, f4, kp4, kv4 = ball_with_gravity(4)
    g16, f16, kp16, kv16 = ball_with_gravity(16)
    W = np.einsum("iab,icb->iac", *(2 * [np.random.default_rng(0).normal(size=(4, 3, 3))]))
    W += np.eye(3)
    cases: list[tuple[str, Callable[[str], object]]] = [
        (
            "paper sphere, 4 contacts, scalar gains, record every step",
            lambda b: simulate(g, d, T, dt, forces=f, kp=kp, kv=5.0, backend=b),
        ),
        (
            "paper sphere, 4 contacts, scalar gains, record every 10th",
            lambda b: simulate(g, d, T, dt, forces=f, kp=kp, kv=5.0, record_every=10, backend=b),
        ),
        (
            "ball under gravity, 4 contacts, selected gains",
            lambda b: simulate(g4, d, T, dt, forces=f4, kp=kp4, kv=kv4, backend=b),
        ),
        (
            "ball under gravity, 16 contacts, selected gains",
            lambda b: simulate(g16, d, T, dt, forces=f16, kp=kp16, kv=kv16, backend=b),
        ),
        (
            "paper sphere, 4 contacts, (n, 3, 3) matrix gains",
            lambda b: simulate(g, d, T, dt, forces=f, kp=kp * W, kv=5.0 * W, backend=b),
        ),
    ]
    t0 = time.perf_counter()
    simulate(g, d, 0.01, dt, forces=f, kp=kp, backend="compiled")  # compile (or load) once
    print(f"compiled kernel ready in {time.perf_counter() - t0:.2f} s (numba; cached on disk)")
    print(
        f"handctrl.sim real-time factor (simulated s / wall s), dt = 1 ms, {T:g} s per run, "
        f"median of {reps} (min-max); python = the pure path, compiled = the Numba kernel"
    )
    print(f"  {'case':58s} {'python':>16s} {'compiled':>18s}  ratio")
    for name, fn in cases:
        py = median_factor(functools.partial(fn, "python"), T, reps)
        nb = median_factor(functools.partial(fn, "compiled"), T, reps)
        mp, mn = statistics.median(py), statistics.median(nb)
        print(
            f"  {name:58s} {mp:7.1f}x ({min(py):.0f}-{max(py):.0f})  {mn:8.1f}x "
            f"({min(nb):.0f}-{max(nb):.0f})  {mn / mp:5.1f}x"
        )
    # where the time goes: the pure-Python integrator alone
    model = ObjectModel(resolve_inputs(g, forces=f, kp=kp, kv=5.0))
    state = model.initial_state(d)
    steps = int(T / dt)
    per_step = []
    for _ in range(reps):
        buf: list[float] = []
        t0 = time.perf_counter()
        integrate(model.rhs, state, dt, steps, buf)
        per_step.append((time.perf_counter() - t0) / steps * 1e6)
    print(
        f"  integrator alone (RKMK4 step, 4 stages): median {statistics.median(per_step):.2f} "
        "us/step; the rest is the vectorised cone check and recording"
    )
    if args.predictions:
        predictions()


# -- prediction vs. simulation (``--predictions``) -------------------------------------------


def random_unstable(seed: int) -> tuple[hc.Grasp, np.ndarray]:
    """As in tests/sim/cases.py: a random sphere/box grasp under gravity, status "unstable"."""
    rng = np.random.default_rng(7000 + seed)
    while True:
        d = rng.normal(size=(4, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        mu = rng.uniform(0.4, 0.9)
        if seed % 2 == 0:
            shape: Sphere | Box = Sphere.with_mass(0.05, 0.3)
            p, nrm = 0.05 * d, -d
        else:
            shape = Box.with_mass((0.08, 0.06, 0.04), 0.3)
            axis = np.argmax(np.abs(d) / shape.half, axis=1)
            p = d / np.max(np.abs(d) / shape.half, axis=1, keepdims=True)
            nrm = np.zeros((4, 3))
            nrm[np.arange(4), axis] = -np.sign(p[np.arange(4), axis])
        g = hc.Grasp.with_gravity(p, nrm, mu, shape.mass, inertia=shape.inertia, f_max=20.0)
        plan = hc.plan_forces(g.replace(mu=0.8 * g.mu), reference=2.0)
        if plan.status == "unstable":
            return g, plan.forces


def _rate(traj: Trajectory) -> float:
    k = len(traj.time) // 2
    return float(np.polyfit(traj.time[k:], np.log(traj.deviation[k:]), 1)[0])


def _threshold(slips: Callable[[float], bool], hi: float, iters: int = 20) -> float:
    lo = 0.0
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if slips(mid) else (mid, hi)
    return 0.5 * (lo + hi)


def predictions() -> None:
    """Print the prediction-vs-simulation table (a minute or two)."""
    cases = [
        ("paper sphere ψ=π/4 f_t=0", paper_sphere(np.pi / 4, 0.0)),
        ("paper sphere ψ=π/6 f_t=0.5", paper_sphere(np.pi / 6, 0.5)),
    ]
    cases += [
        (f"random {'sphere' if s % 2 == 0 else 'box'} #{s}", random_unstable(s)) for s in range(24)
    ]
    print("\n1. Lower bound: k_p = 0.9 / 1.1 × lower, damping of the selector at 1.1 × lower")
    print(
        f"  {'case':28s} {'lower':>8s} {'σ(0.9)':>8s} {'fit':>8s} {'growth':>8s} "
        f"{'σ(1.1)':>8s} {'fit':>8s} {'growth':>8s}  agree"
    )
    agree = 0
    worst = 0.0
    for name, (g, f) in cases:
        lo = gain_bounds(g, f, disturbance=1e-4).lower
        K = stiffness_tensor(g.points, f)
        kv, _ = suggest_damping(g, g.points, 0.5 * (K + K.T), np.ones(g.n), 1.1 * lo)
        weak = linear_model(g, forces=f, kp=0.9 * lo, kv=kv).unstable_direction
        weak = weak / np.linalg.norm(weak[3:])
        d = Disturbance(translation=1e-4 * weak[:3], rotation=1e-4 * weak[3:])
        row = []
        ok = True
        for factor in (0.9, 1.1):
            lm = linear_model(g, forces=f, kp=factor * lo, kv=kv)
            T = float(np.clip(5.0 / abs(lm.growth_rate), 1.0, 30.0))
            tr = simulate(g, d, T, 1e-3, forces=f, kp=factor * lo, kv=kv, record_every=10)
            rate = _rate(tr)
            worst = max(worst, abs(rate / lm.growth_rate - 1))
            ok &= (tr.growth() > 20) if factor < 1 else (tr.growth() < 0.05)
            row += [lm.growth_rate, rate, tr.growth()]
        agree += ok
        print(f"  {name:28s} {lo:8.4g} " + " ".join(f"{x:8.4g}" for x in row) + f"  {ok}")
    print(f"  agree: {agree}/{len(cases)}; largest |fitted rate / predicted − 1| = {worst:.2%}")
    print(
        "\n2. Translation slip threshold (k_p = geometric mean of the window for d = "
        "max_disturbance/2)"
    )
    print(
        f"  {'case':28s} {'d* pred':>10s} {'worst obs':>10s} {'ratio':>7s} "
        f"{'s(u) rest':>10s} {'s(u) run':>10s} {'ratio':>7s}"
    )
    rng = np.random.default_rng(0)
    ratios_u = []
    for name, (g, f) in cases:
        md = gain_bounds(g, f, disturbance=1e-4).max_disturbance
        gb = gain_bounds(g, f, disturbance=0.5 * md)
        kp, kv = gb.kp, gb.kv
        T = float(np.clip(5.0 * linear_model(g, forces=f, kp=kp, kv=kv).time_constant, 1, 5))
        wt = worst_translation(g, forces=f, kp=kp)

        def run_slips(
            s: float,
            u: np.ndarray,
            T: float = T,
            kp: float = kp,
            kv: float = kv,
            g: hc.Grasp = g,
            f: np.ndarray = f,
        ) -> bool:
            tr = simulate(
                g, Disturbance(translation=s * u), T, 1e-3, forces=f, kp=kp, kv=kv, record_every=100
            )
            return tr.slipped

        obs = _threshold(functools.partial(run_slips, u=wt.direction), 2 * wt.size, 14)
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)

        def rest_slips(
            s: float, u: np.ndarray = u, kp: float = kp, g: hc.Grasp = g, f: np.ndarray = f
        ) -> bool:
            _, m = contact_forces(g, s * u[None], np.eye(3)[None], forces=f, kp=kp)
            return bool((m < -1e-9 * np.abs(f).max()).any())

        hi = wt.size
        while not rest_slips(hi) and hi < 1e3 * wt.size:
            hi *= 2
        if rest_slips(hi):
            s_rest = _threshold(rest_slips, hi, 40)
            s_run = _threshold(functools.partial(run_slips, u=u), 1.2 * s_rest, 14)
            ratios_u.append(s_run / s_rest)
            tail = f"{s_rest:10.4g} {s_run:10.4g} {s_run / s_rest:7.4f}"
        else:
            tail = f"{'never':>10s}"
        print(f"  {name:28s} {wt.size:10.4g} {obs:10.4g} {obs / wt.size:7.4f} {tail}")
    print(
        f"  random directions: run/rest threshold min {min(ratios_u):.4f}, "
        f"median {statistics.median(ratios_u):.4f}"
    )
    print("\n3. Rotation: certified upper(θ) vs the limit sampled over 3000 axes at rest")
    axes = _fibonacci(3000)
    for name, (g, f) in cases[2:14]:
        lo = gain_bounds(g, f, disturbance=1e-4).lower
        theta = next(
            t
            for t in (0.2, 0.05, 0.01, 0.002, 0.001, 5e-4, 2e-4)
            if gain_bounds(g, f, rotation=t).upper > 1.3 * lo
        )
        gb = gain_bounds(g, f, rotation=theta)
        R = rotation_matrix(theta * axes)
        zero = np.zeros((len(axes), 3))

        def sampled_slips(
            k: float, R: np.ndarray = R, g: hc.Grasp = g, f: np.ndarray = f, zero: np.ndarray = zero
        ) -> bool:
            _, m = contact_forces(g, zero, R, forces=f, kp=k)
            return bool((m < 0).any())

        true = _threshold(sampled_slips, 3 * gb.upper, 30)
        print(
            f"  {name:28s} θ = {theta:5.3f}: upper {gb.upper:8.4g}, sampled {true:8.4g}, "
            f"ratio {gb.upper / true:.4f}"
        )


if __name__ == "__main__":
    main()
