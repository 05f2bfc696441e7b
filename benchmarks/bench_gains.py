"""Gain selector speed, in one run with anchors beside every row (medians and minimums; ratios).

Rows (issue 11 item 5, issue 14):

- ``gain_bounds`` translations (paper sphere; a random ball grasp): budget <= 60 µs;
- ``gain_bounds`` with rotations: budget <= 2 ms;
- ``gain_bounds_batch`` over (B, 4, 3) arrays: budget >= 200 000 grasps/s/core, beside the batch
  L-S-V screening (``analyze_batch``) as its anchor;
- the rolling contact model against the point model with the same 6×6 weights and disturbance
  (the 4 cm ball of issue 14, 12 mm pads, the 200 g weight carried by friction): budget <= 3×
  (interleaved, the median of the per-repetition ratios; the rolling NumPy path beside it).

The anchor of the single-grasp rows is one ``numpy.linalg.eigh`` of a 3×3 (the machine's numpy
call cost): on a loaded machine read the ratios, not the microseconds.
Also reports the tightness of the certified rotational bound against the paper's closed form for
the sphere, f_n(sin θ + μ cos θ)/(a(sin θ − μ(1 − cos θ))).

Run:  python benchmarks/bench_gains.py [--repeat 7] [--batch 200000]
"""

from __future__ import annotations

import argparse
import os
import timeit
from functools import partial

import numpy as np

import handctrl as hc
from handctrl.planning.options import BACKEND_ENV
from handctrl.shapes import Sphere, SuperEllipse


def best(fn, number: int, repeat: int) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """(minimum, median) seconds per call over ``repeat`` runs of ``number`` calls."""
    runs = np.array(timeit.repeat(fn, number=number, repeat=repeat)) / number
    return float(runs.min()), float(np.median(runs))


def ball(mass: float = 0.2) -> tuple[hc.Grasp, np.ndarray, np.ndarray]:
    """The 4 cm ball of issue 14: four contacts on the equator, 2 N grip, the weight by friction,
    K_i = k_p diag(I, l² I) with l = 12 mm."""
    az = np.radians([180.0, -40.0, 0.0, 40.0])
    P = 0.04 * np.stack([np.cos(az), np.sin(az), 0 * az], axis=1)
    N = -P / 0.04
    fn = np.array([2.0 * (1 + 2 * np.cos(np.radians(40))), 2.0, 2.0, 2.0])
    F = fn[:, None] * N
    A = np.stack([np.ones(4), P[:, 0], P[:, 1]])
    F[:, 2] += np.linalg.lstsq(A, np.array([mass * 9.81, 0, 0]), rcond=None)[0]
    W = np.zeros((4, 6, 6))
    W[:, :3, :3] = np.eye(3)
    W[:, 3:, 3:] = 0.012**2 * np.eye(3)
    return hc.Grasp(P, N, 1.0, wrench=[0, 0, -mass * 9.81, 0, 0, 0], f_min=0.0), F, W


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--batch", type=int, default=200_000)
    args = parser.parse_args(argv)
    rep = args.repeat
    ok = True
    anchor = best(lambda: np.linalg.eigh(np.eye(3)), 2000, rep)[0]
    mu, a = 0.2, 0.1
    c = SuperEllipse(a, a, 2.0).contacts(0.6, fn=1.0, ft=0.0)
    cases = {"paper sphere": (c.grasp(mu, f_min=0.0), c.forces)}
    rng = np.random.default_rng(1)
    d = rng.normal(size=(4, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    g = hc.Grasp.with_gravity(0.04 * d, -d, 0.8, 0.2, f_max=10.0)
    cases["random ball grasp"] = (g, hc.plan_forces(g, reference=2.0).forces)
    print(f"anchor: numpy eigh of a 3×3 = {anchor * 1e6:.2f} µs (machine numpy call cost)")
    print(f"{'row':<44} {'min':>10} {'median':>10} {'/anchor':>8} {'budget':>12}  ok")
    for name, (grasp, f) in cases.items():
        for label, kw, number, unit, budget in (
            ("translations", {"disturbance": 0.005}, 300, "µs", 60e-6),
            ("rotations", {"disturbance": 0.003, "rotation": 0.05}, 10, "ms", 2e-3),
        ):
            # the compiled path and the NumPy path interleaved (HANDCTRL_PLAN_BACKEND is read
            # at each call), the NumPy path as the row's anchor
            runs: dict[str, list[float]] = {"numba": [], "numpy": []}
            for _ in range(rep):
                for backend in runs:
                    os.environ[BACKEND_ENV] = backend
                    call = partial(hc.gain_bounds, grasp, f, **kw)
                    t1 = timeit.timeit(call, number=number)
                    runs[backend].append(t1 / number)
            os.environ.pop(BACKEND_ENV, None)
            t = (min(runs["numba"]), float(np.median(runs["numba"])))
            t_np = float(np.median(runs["numpy"]))
            good = t[1] <= budget
            ok &= good
            scale = 1e6 if unit == "µs" else 1e3
            print(
                f"{'gain_bounds ' + label + ', ' + name:<44} {t[0] * scale:8.2f}{unit} "
                f"{t[1] * scale:8.2f}{unit} {t[1] / anchor:8.1f} "
                f"{'<= ' + f'{budget * scale:g} ' + unit:>12}  {'yes' if good else 'MISSED'}"
                f"   (NumPy path {t_np * scale:.2f} {unit}: {t_np / t[1]:.1f}× slower)"
            )

    # batch gains, beside the batch screening
    B = args.batch
    d = rng.normal(size=(B, 4, 3))
    d /= np.linalg.norm(d, axis=2, keepdims=True)
    P, N = 0.04 * d, -d
    F = rng.uniform(0.5, 2.0, size=(B, 4, 1)) * N + 0.05 * rng.normal(size=(B, 4, 3))
    tb = best(lambda: hc.gain_bounds_batch(P, N, F, 0.8, disturbance=0.002), 1, 3)
    ts = best(lambda: hc.analyze_batch(P, F), 1, 3)
    rate = B / tb[0]
    good = rate >= 200_000
    ok &= good
    print(
        f"{'gain_bounds_batch, B = ' + str(B):<44} {rate:9.0f}/s {B / tb[1]:9.0f}/s"
        f" {tb[0] / ts[0]:7.2f}× {'>= 200000/s':>12}  {'yes' if good else 'MISSED'}"
        f"   (anchor analyze_batch {B / ts[0]:.0f}/s)"
    )

    # rolling against point, same inputs, interleaved (each repetition times both: the ratio is
    # the median of the per-repetition ratios); the rolling model's NumPy path beside it
    grasp, f, W = ball()
    for control in ("centre", "contact"):
        pads = Sphere(0.04).pads(grasp.points, 0.012, control=control)
        point = partial(hc.gain_bounds, grasp, f, weights=W, disturbance=1e-3)
        rolling = partial(point, contact_model="rolling", pads=pads)
        rolling()  # the compiled kernels' first call (cached compile) outside the timing
        t_p, t_r, t_n = [], [], []
        for _ in range(rep):
            os.environ.pop(BACKEND_ENV, None)
            t_p.append(timeit.timeit(point, number=20) / 20)
            t_r.append(timeit.timeit(rolling, number=5) / 5)
            os.environ[BACKEND_ENV] = "numpy"
            t_n.append(timeit.timeit(rolling, number=5) / 5)
        os.environ.pop(BACKEND_ENV, None)
        ratio = float(np.median(np.array(t_r) / np.array(t_p)))
        good = ratio <= 3.0
        ok &= good
        tr, tp, tn = (float(np.median(t)) for t in (t_r, t_p, t_n))
        print(
            f"{'rolling/point, ball, ' + control:<44} {min(t_r) * 1e3:8.2f}ms {tr * 1e3:8.2f}ms"
            f" {ratio:7.2f}× {'<= 3×':>12}  {'yes' if good else 'MISSED'}"
            f"   (point {tp * 1e3:.2f} ms; rolling NumPy path {tn * 1e3:.2f} ms: "
            f"{float(np.median(np.array(t_n) / np.array(t_p))):.2f}× the point model)"
        )

    grasp = c.grasp(mu, f_min=0.0)
    print("\ncertified rotational bound vs the closed form (sphere, f_t = 0, about z)")
    print(f"{'θ [rad]':>8} {'closed form':>12} {'certified':>10} {'ratio':>8}")
    for theta in (0.02, 0.05, 0.1, 0.3):
        exact = (np.sin(theta) + mu * np.cos(theta)) / (
            a * (np.sin(theta) - mu * (1 - np.cos(theta)))
        )
        got = hc.gain_bounds(grasp, c.forces, rotation=theta, planar=True).upper
        print(f"{theta:8.2f} {exact:12.3f} {got:10.3f} {got / exact:8.4f}")
        ok &= got <= exact * (1 + 1e-9)
    print("\nall budgets met" if ok else "\nBUDGET MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
