"""The compiled elimination of the pads and energy margin (handctrl.gains.compiled_rolling)
against the numpy path of the rolling model (handctrl.gains.rolling.eliminate, the margin of
handctrl.gains.rolling_bounds) array by array — hard, soft, elastic-spin and rigid-direction
pads — and whole gain_bounds under the rolling and soft models on both backends."""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from handctrl.gains import rolling_bounds as rb
from handctrl.gains.compiled_rolling import eliminate_pads
from handctrl.gains.pads import Pads, contact_kinematics
from handctrl.gains.rolling import eliminate
from handctrl.planning.options import BACKEND_ENV
from handctrl.shapes import Sphere
from tests.gains import rolling_cases as rc
from tests.gains.test_rolling import _rigid_directions
from tests.gains.test_rolling_bounds import ball_grasp, lever

VARIANTS = ["centre", "contact", "soft", "spin", "rigid2", "rigid3"]


def _model(shape, n, variant, seed=3):
    sh, _, P, N, F, K, _ = rc.grasp(shape, n, seed=seed)
    W = K / 300.0
    kw = {"control": "contact" if variant == "contact" else "centre"}
    if variant == "soft":
        kw["torsional_friction"] = 0.01
    if variant == "spin":
        kw["spin_stiffness"] = 0.02
    if variant.startswith("rigid"):
        Ns, K = _rigid_directions(np.random.default_rng(seed), n, K, int(variant[-1]))
        W, kw["constraints"] = K / 300.0, Ns
    kw["base_stiffness"] = 0.1 * K  # a fixed part beside the gain-scaled one
    kin = contact_kinematics(sh.pads(P, rc.PAD, **kw), N, n)
    return rb.RollingGrasp.create(P, N, F, np.full(n, 0.8), kin, W, None, False)


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize(("shape", "n"), [("ball", 3), ("box", 4), ("cylinder", 3)])
def test_elimination_equals_the_numpy_path(shape, n, variant):
    g = _model(shape, n, variant)
    rng = np.random.default_rng(5)
    ks = 10.0 ** rng.uniform(-1, 5, size=(7, n))
    got = eliminate_pads(g.fixed.full, g.scaled.full, ks)
    assert got is not None
    Kr, Xi, pp = got
    blocks = g.blocks(ks)
    Kr_np, Phi_np = eliminate(blocks)
    size = np.abs(Kr_np).max(axis=(-1, -2), keepdims=True)
    np.testing.assert_allclose(Kr, Kr_np, rtol=0, atol=1e-11 * size.max())
    np.testing.assert_allclose(pp, blocks.pp, rtol=1e-15, atol=0)
    Phi = Xi if g.fixed.hard else g.fixed.phi_q + g.fixed.phi_x @ Xi
    np.testing.assert_allclose(Phi, Phi_np, rtol=0, atol=1e-10 * max(np.abs(Phi_np).max(), 1))


@pytest.mark.parametrize("variant", VARIANTS)
def test_rolling_grasp_paths_agree(monkeypatch, variant):
    """RollingGrasp.eliminate / rates / response on both backends (compiled: the kernels)."""
    g = _model("ball", 4, variant, seed=8)
    k = np.array([[30.0, 50.0, 80.0, 120.0], [300.0, 10.0, 1e3, 2.0]])
    out = {}
    for backend in ("numpy", "numba"):
        monkeypatch.setenv(BACKEND_ENV, backend)
        out[backend] = (*g.eliminate(k), *g.rates(k), g.response(40.0).stiffness)
    for a, b in zip(out["numba"], out["numpy"], strict=True):
        size = np.abs(b).max(initial=1e-300)
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-10 * size)


def test_singular_pad_block_falls_back():
    """Pads free to rotate (no rotational stiffness): the kernel declines, the numpy path
    decides (here: an inf bound with three neutral rotations) on both backends."""
    g, F = ball_grasp()
    pads = Sphere(0.04).pads(g.points, rc.PAD)
    kin = contact_kinematics(pads, g.normals, 4)
    W = hc.gains.models.model_weights(lever(0.0), 4, "rolling")
    model = rb.RollingGrasp.create(g.points, g.normals, F, g.mu, kin, W, None, False)
    assert eliminate_pads(model.fixed.full, model.scaled.full, np.full((1, 4), 50.0)) is None


def _energy_cases():
    out = []
    for variant in ("centre", "contact", "soft", "rigid2"):
        out.append(_model("cylinder", 4, variant, seed=6))
    g, F = ball_grasp(mass=0.2)
    for control in ("centre", "contact"):
        pads = Sphere(0.04).pads(g.points, rc.PAD, control=control)
        kin = contact_kinematics(pads, g.normals, 4)
        W = hc.gains.models.model_weights(lever(0.012), 4, "rolling")
        out.append(rb.RollingGrasp.create(g.points, g.normals, F, g.mu, kin, W, None, False))
    return out


@pytest.mark.parametrize("case", range(6))
def test_energy_margin_equals_the_numpy_path(monkeypatch, case):
    g = _energy_cases()[case]
    neutral = np.zeros((0, 6)) if case % 2 else np.array([[0, 0, 0, 0, 0, 1.0]])
    ks = np.geomspace(1e-3, 1e6, 31)
    vals = {}
    for backend in ("numpy", "numba"):
        monkeypatch.setenv(BACKEND_ENV, backend)
        vals[backend] = rb._margin_fn(g, neutral, 0.05)(ks)
    np.testing.assert_allclose(
        vals["numba"], vals["numpy"], rtol=1e-9, atol=1e-9 * np.abs(vals["numpy"]).max()
    )


def _bounds_cases():
    g, F = ball_grasp(mass=0.2)
    out = []
    for control in ("centre", "contact"):
        pads = Sphere(0.04).pads(g.points, rc.PAD, control=control)
        for kw in ({"disturbance": 1e-3}, {"disturbance": 1e-3, "rotation": 0.03}):
            out.append((g, F, dict(weights=lever(0.012), contact_model="rolling", pads=pads, **kw)))
    soft = Pads(0.0, torsional_friction=0.005, control="contact")
    out.append(
        (
            g,
            F,
            {"weights": lever(0.012), "contact_model": "soft", "pads": soft, "disturbance": 1e-3},
        )
    )
    for shape, n in (("box", 3), ("cylinder", 4), ("superellipse4", 3)):
        sh, _, P, N, Fr, K, _ = rc.grasp(shape, n, seed=2)
        gr = hc.Grasp(P, N, 0.8, f_min=0.0)
        pads = sh.pads(P, rc.PAD, control="centre")
        kw = {"weights": K / 300.0, "contact_model": "rolling", "pads": pads, "disturbance": 1e-3}
        out.append((gr, Fr, kw))
    return out


@pytest.mark.parametrize("case", range(8))
def test_gain_bounds_equal_on_both_backends(monkeypatch, case):
    """Every bound of the rolling/soft window within 1e-6 (the root searches stop within 1e-9)."""
    g, F, kw = _bounds_cases()[case]
    res = {}
    for backend in ("numpy", "numba"):
        monkeypatch.setenv(BACKEND_ENV, backend)
        res[backend] = hc.gain_bounds(g, F, **kw)
    a, b = res["numba"], res["numpy"]
    for name in ("lower", "upper", "upper_translation", "contact_lower", "max_disturbance"):
        x, y = getattr(a, name), getattr(b, name)
        assert x == pytest.approx(y, rel=1e-6, abs=1e-12), name
    for name in ("lower_per_contact", "upper_per_contact"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-6, atol=1e-12)
    assert a.neutral == b.neutral and a.asymmetry == pytest.approx(b.asymmetry, abs=1e-9)
