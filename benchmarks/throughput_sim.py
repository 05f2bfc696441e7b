"""Issue 11's rows of handctrl.sim in one run, old and new side by side: the MuJoCo closed loop
against a bare mj_step replay, and the object simulation at dt = 1 ms (pure Python vs the
compiled kernel). Writes docs/results/throughput_sim.md.

Run:  python -m benchmarks.throughput_sim [--repeats 5]
"""

from __future__ import annotations

import argparse
import functools
import statistics
import sys
import time
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make the repository root importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.bench_mujoco import speed
from benchmarks.bench_sim import median_factor, paper_sphere
from handctrl.gains import gain_bounds
from handctrl.hand import Hand
from handctrl.sim import Disturbance, simulate

OUT = Path(__file__).resolve().parents[1] / "docs" / "results" / "throughput_sim.md"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    hand = Hand.allegro()
    m = speed(hand, args.repeats)
    g, f = paper_sphere()
    kp = 1.5 * gain_bounds(g, f, disturbance=1e-3).lower
    d = Disturbance(translation=[1e-3, -5e-4, 2e-4], rotation=[0.02, -0.01, 0.03])
    simulate(g, d, 0.01, 1e-3, forces=f, kp=kp, backend="compiled")  # compile or load once
    T = 10.0

    def run(backend: str) -> object:
        return simulate(g, d, T, 1e-3, forces=f, kp=kp, kv=5.0, backend=backend)

    py = median_factor(functools.partial(run, "python"), T, args.repeats)
    nb = median_factor(functools.partial(run, "compiled"), T, args.repeats)
    rows = [
        "| quantity | before (measured now) | now | target |",
        "|---|---|---|---|",
        f"| MuJoCo closed loop (allegro ball, 3 s at 1 kHz) | {1e-3 / m['old']:.1f}× real time, "
        f"{m['old'] / m['bare']:.2f}× bare mj_step | {1e-3 / m['new']:.1f}× real time, "
        f"{m['new'] / m['bare']:.2f}× bare ({(m['new'] - m['controller']) / m['bare']:.2f}× "
        f"without HandController.step's {m['controller'] * 1e6:.0f} µs) | ≥ 15×, ≤ 1.5× |",
        f"| object simulation, dt = 1 ms (paper sphere, 10 s) | {statistics.median(py):.0f}× "
        f"real time (pure Python) | {statistics.median(nb):.0f}× (compiled kernel, numba; pure "
        f"path kept) | ≥ 100× |",
    ]
    text = "\n".join(
        [
            "# handctrl.sim throughput (issue 11), one run",
            "",
            f"Medians of {args.repeats} runs, measured side by side on the shared 2-core machine "
            f"(loaded; read the ratios). {time.strftime('%Y-%m-%d')}. bare mj_step replay: "
            f"{m['bare'] * 1e6:.1f} µs per step.",
            "",
            *rows,
            "",
        ]
    )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
