"""HandController.step on the Allegro hand: tick time against the bare Pinocchio calls, and heap.

Budget (issue 11, item 5): the Allegro step (Cartesian law with the null-space term) <= 20 µs
median and <= 3x the bare Pinocchio calls it makes (computeJointJacobians +
updateFramePlacements + computeGeneralizedGravity), measured interleaved in the same run, for the
default backend (the compiled Numba tick when the ``fast`` extra is installed); the NumPy
fallback is timed beside it, and so is the older anchor (the bare calls plus one
getFrameJacobian per fingertip). No heap growth over 1 000 000 ticks (tracemalloc).

Run:  python benchmarks/bench_controller.py [--ticks 1000000] [--rounds 300]
"""

from __future__ import annotations

import argparse
import functools
import time
import tracemalloc
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from handctrl.control import HandController
from handctrl.hand import Hand

BATCH = 50  # calls per timed batch (short: on a loaded machine a long batch is preempted)


def _batch_time(fn: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    for _ in range(BATCH):
        fn()
    return (time.perf_counter() - t0) / BATCH


def setup(
    backend: str | None = None,
) -> tuple[Hand, HandController, HandController, np.ndarray, np.ndarray]:
    hand = Hand.allegro()
    q_plan = np.array(hand.q_pregrasp)
    x_plan = hand.fingertip_positions(q_plan)
    grip = x_plan.mean(axis=0) - x_plan  # ~2 N per finger towards the fingertips' centroid
    forces = 2.0 * grip / np.linalg.norm(grip, axis=1, keepdims=True)
    cart, joint = (
        HandController(
            hand,
            x_plan,
            forces,
            kp=500.0,
            kv=2.0,
            null_kp=0.05,
            null_kv=0.002,
            q_target=q_plan,
            mode=mode,
            backend=backend,
        )
        for mode in ("cartesian", "joint")
    )
    rng = np.random.default_rng(0)
    q = q_plan + 0.01 * rng.standard_normal(hand.nq)
    dq = 0.05 * rng.standard_normal(hand.nv)
    return hand, cart, joint, q, dq


BARE = "bare pinocchio (the 3 calls)"
OLD_ANCHOR = "bare + 4 getFrameJacobian"


def timing(rounds: int) -> tuple[dict[str, tuple[float, float]], str]:
    """(median, minimum) [µs] of every case, interleaved; and the default backend's name."""
    hand, cart, joint, q, dq = setup()
    _h, cart_np, joint_np, _q, _dq = setup("numpy")
    model, data = hand.model, hand.model.createData()
    fids, lwa = hand.tip_frame_ids, pin.LOCAL_WORLD_ALIGNED
    out = np.empty(hand.nv)

    def bare() -> None:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.computeGeneralizedGravity(model, data, q)

    def bare_jacobians() -> None:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for f in fids:
            pin.getFrameJacobian(model, data, f, lwa)
        pin.computeGeneralizedGravity(model, data, q)

    default = cart.backend
    cases: dict[str, Callable[[], object]] = {
        BARE: bare,
        OLD_ANCHOR: bare_jacobians,
        f"step, cartesian + null space ({default})": functools.partial(cart.step, q, dq),
        f"step, cartesian + null space, out= ({default})": functools.partial(cart.step, q, dq, out),
        f"step, joint mode ({default})": functools.partial(joint.step, q, dq),
        "step, cartesian + null space (numpy)": functools.partial(cart_np.step, q, dq),
        "step, joint mode (numpy)": functools.partial(joint_np.step, q, dq),
    }
    samples: dict[str, list[float]] = {k: [] for k in cases}
    for fn in cases.values():  # warm up
        _batch_time(fn)
    for _ in range(rounds):  # interleaved: every case sees the same machine load
        for name, fn in cases.items():
            samples[name].append(_batch_time(fn))
    for ctrl in (cart, cart_np):
        if ctrl.status.fault or ctrl.status.saturated:
            raise RuntimeError(f"the benchmarked tick is not the nominal one: {ctrl.status}")
    stats = {k: (float(np.median(v)) * 1e6, float(np.min(v)) * 1e6) for k, v in samples.items()}
    return stats, default


def heap_growth(ticks: int, backend: str | None = None) -> tuple[int, int]:
    """Traced heap after minus before ``ticks`` ticks, and the peak above the start [bytes]."""
    _hand, cart, _joint, q, dq = setup(backend)
    for _ in range(5_000):
        cart.step(q, dq)
    tracemalloc.start()
    try:
        start, _ = tracemalloc.get_traced_memory()
        for _ in range(ticks):
            cart.step(q, dq)
        end, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return end - start, peak - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=1_000_000, help="ticks for the heap check")
    parser.add_argument("--rounds", type=int, default=300, help="timed batches per case")
    args = parser.parse_args(argv)

    stats, default = timing(args.rounds)
    bare = stats[BARE][0]
    print(
        f"HandController.step, Allegro (16 joints, 4 fingertips), median (min) of {args.rounds} "
        f"batches of {BATCH} calls; default backend: {default}"
    )
    for name, (us, low) in stats.items():
        print(f"  {name:<52s} {us:7.2f} µs ({low:6.2f})   {us / bare:5.2f}x bare")
    step = stats[f"step, cartesian + null space ({default})"][0]
    ok_time = step <= 20.0
    ok_ratio = step <= 3.0 * bare
    print(
        f"  budget ({default}): <= 20 µs: {step:.2f} µs {'PASS' if ok_time else 'FAIL'}; "
        f"<= 3x bare: {step / bare:.2f}x {'PASS' if ok_ratio else 'FAIL'}"
    )

    ok_heap = True
    for backend in dict.fromkeys([default, "numpy"]):
        growth, peak = heap_growth(args.ticks, backend)
        ok = growth < 64 * 1024
        ok_heap &= ok
        print(
            f"heap over {args.ticks:,} ticks ({backend}, tracemalloc): growth {growth:+,d} B, "
            f"peak {peak:,d} B above start: {'PASS' if ok else 'FAIL'}"
        )
    return 0 if ok_time and ok_ratio and ok_heap else 1


if __name__ == "__main__":
    raise SystemExit(main())
