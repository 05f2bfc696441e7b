"""The compiled kernel (Numba, extra ``fast``) integrates the scheme of the pure-Python path: the
same trajectories to rounding, for scalar and matrix gains, gravity, planar motion and overflow."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from handctrl.errors import GraspError
from handctrl.scenario import build_scenario
from handctrl.sim import Disturbance, ObjectModel, compiled, resolve_inputs, simulate
from tests.sim.cases import paper_sphere, random_unstable

D = Disturbance(
    translation=[1e-3, -5e-4, 2e-4],
    rotation=[0.02, -0.01, 0.03],
    velocity=[0.01, 0.0, -0.02],
    angular_velocity=[0.1, -0.3, 0.2],
)


def _both(*args: object, **kwargs: object) -> tuple:
    a = simulate(*args, backend="python", **kwargs)  # type: ignore[arg-type]
    b = simulate(*args, backend="compiled", **kwargs)  # type: ignore[arg-type]
    return a, b


def _same(a, b) -> None:  # type: ignore[no-untyped-def]
    np.testing.assert_array_equal(a.time, b.time)
    scale = np.abs(a.positions).max()
    np.testing.assert_allclose(b.positions, a.positions, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(b.rotations, a.rotations, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.contact_forces, a.contact_forces, rtol=0, atol=1e-10)
    assert [(e.contact, e.step) for e in a.slips] == [(e.contact, e.step) for e in b.slips]
    assert a.finite == b.finite


def test_compiled_scalar_and_matrix_gains_match_python() -> None:
    g, f = paper_sphere()
    _same(*_both(g, D, 2.0, 1e-3, forces=f, kp=15.0, kv=5.0))
    rng = np.random.default_rng(1)
    W = np.einsum("iab,icb->iac", *(2 * [rng.normal(size=(4, 3, 3))])) + np.eye(3)
    _same(*_both(g, D, 1.0, 1e-3, forces=f, kp=20.0 * W, kv=W, record_every=7))
    g2, f2 = random_unstable(3)  # gravity, a full inertia, slips
    _same(*_both(g2, D, 1.5, 1e-3, forces=f2, kp=60.0, kv=2.0))


def test_compiled_planar_motion_matches_python() -> None:
    plan = build_scenario("paper_superellipse_planar").grasp_plan
    d = Disturbance(translation=[1e-3, 5e-4, 0.0], rotation=[0.0, 0.0, 0.02])
    a, b = _both(plan, d, 1.0, 1e-3)
    _same(a, b)
    assert np.abs(b.positions[:, 2]).max() == 0.0


def test_compiled_overflow_stops_at_the_last_finite_state() -> None:
    g, f = paper_sphere()
    a, b = _both(g, Disturbance(translation=[1e-3, 0, 0]), 10.0, 0.05, forces=f, kp=1e6)
    assert not a.finite and not b.finite
    assert np.isfinite(b.positions).all()


def test_the_kernel_source_is_the_scheme_uncompiled() -> None:
    """The kernel's Python source (what Numba compiles) run as plain Python: the same steps."""
    g, f = paper_sphere()
    inp = resolve_inputs(g, forces=f, kp=15.0, kv=5.0)
    m = ObjectModel(inp)
    s0 = np.array(m.initial_state(D))
    j = m.J
    out = np.empty((5, 13))
    py = getattr(compiled._integrate, "py_func", compiled._integrate)
    py(s0, 1e-3, 5, m.B, m.rho, m.K.reshape(-1, 9), m.D.reshape(-1, 9), m.wrench,
       1.0 / inp.mass, 1.0 / j, np.array([j[2] - j[1], j[0] - j[2], j[1] - j[0]]), False, out)  # fmt: skip
    ref = simulate(g, D, 5e-3, 1e-3, forces=f, kp=15.0, kv=5.0, backend="python")
    np.testing.assert_allclose(out[:, :3], ref.positions[1:], rtol=0, atol=1e-16)


def test_auto_takes_the_compiled_kernel_only_when_it_pays(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(compiled, "_KERNEL", [])
    assert not compiled.use_compiled("auto", compiled.AUTO_STEPS - 1)
    assert compiled.use_compiled("auto", compiled.AUTO_STEPS) == compiled.available()
    assert not compiled.use_compiled("python", 10**7)
    monkeypatch.setattr(compiled, "available", lambda: False)
    compiled._kernel.cache_clear()
    try:
        assert not compiled.use_compiled("auto", 10**7)
        with pytest.raises(GraspError, match=r"handctrl\[fast\]") as err:
            compiled.use_compiled("compiled", 10)
        assert err.value.argument == "backend"
    finally:
        compiled._kernel.cache_clear()
    g, f = paper_sphere()
    with pytest.raises(GraspError) as err:
        simulate(g, forces=f, kp=1.0, backend="numba")
    assert err.value.argument == "backend"


def test_importing_handctrl_does_not_import_numba() -> None:
    code = "import sys, handctrl, handctrl.sim; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
