"""The sample guard: saturation, bad samples, the last safe command, never raising."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from handctrl.control import HandController, SampleGuard
from handctrl.hand import Hand


def test_torques_are_saturated_and_counted(planned: dict, make) -> None:
    ctrl = make()
    ctrl.update(forces=planned["f"] * 50.0)
    tau = ctrl.step(planned["q"], np.zeros(16))
    assert np.all(np.abs(tau) <= 0.7 + 1e-15)
    assert np.any(np.abs(tau) == 0.7)
    status = ctrl.status
    assert status.saturated > 0
    assert status.saturation_count == 1
    assert not status.fault
    assert np.array_equal(ctrl.last_command, tau)
    assert np.allclose(ctrl.torque_limits, 0.7)
    ctrl.update(forces=planned["f"])
    ctrl.step(planned["q"], np.zeros(16))
    assert ctrl.status.saturated == 0
    assert ctrl.status.saturation_count == 1


@pytest.mark.parametrize("mode", ["cartesian", "joint"])
@pytest.mark.parametrize("bad", ["nan_q", "inf_dq", "q_range", "dq_range", "shape", "junk"])
def test_bad_samples_return_the_last_safe_command(
    allegro: Hand, planned: dict, make, mode: str, bad: str
) -> None:
    ctrl = make(mode=mode)
    q, dq = np.array(planned["q"]), np.zeros(16)
    good = ctrl.step(q, dq)
    bq, bdq = q.copy(), dq.copy()
    if bad == "nan_q":
        bq[5] = np.nan
    elif bad == "inf_dq":
        bdq[2] = np.inf
    elif bad == "q_range":
        bq[1] = allegro.upper[1] + 0.5
    elif bad == "dq_range":
        bdq[9] = 100.0
    elif bad == "shape":
        bq = q[:15]
    else:
        bq = "not a sample"  # type: ignore[assignment]
    tau = ctrl.step(bq, bdq)
    assert np.all(np.isfinite(tau))
    assert np.array_equal(tau, good)
    status = ctrl.status
    assert status.fault
    assert status.fault_count == 1
    assert status.fault_reason
    assert ctrl.step(q, dq) is not None
    assert not ctrl.status.fault
    assert ctrl.status.fault_reason is None


def test_fault_before_the_first_good_tick_returns_gravity_compensation(
    allegro: Hand, planned: dict, make
) -> None:
    ctrl = make()
    q = np.full(16, np.nan)
    tau = ctrl.step(q, np.zeros(16))
    assert np.allclose(tau, allegro.gravity_torques(planned["q"]))
    assert "not finite" in (ctrl.status.fault_reason or "")


def test_array_likes_and_out_are_accepted(planned: dict, make) -> None:
    ctrl = make()
    tau_list = ctrl.step(list(planned["q"]), [0.0] * 16)
    out = np.empty(16)
    tau_arr = ctrl.step(planned["q"], np.zeros(16), out=out)
    assert tau_arr is out
    assert np.allclose(tau_list, out)
    assert not ctrl.status.fault
    bad = ctrl.step(np.full(16, np.nan), np.zeros(16), out=np.empty(16))
    assert np.array_equal(bad, out)  # the last safe command, written to out


def test_the_guard_accepts_exactly_the_range() -> None:
    """q within [lower, upper], |dq| <= dq_max, |τ| <= τ_max (saturated), else rejected."""
    lower, upper = np.array([-1.0, 0.0]), np.array([1.0, np.inf])
    guard = SampleGuard(lower, upper, np.array([2.0, 3.0]), np.array([0.5, np.inf]), np.ones(2))
    assert np.array_equal(guard.last_command, [0.5, 1.0])  # the safe command, saturated

    def tick(q, dq, tau) -> np.ndarray | None:
        def law(out: np.ndarray) -> None:
            assert np.array_equal(guard.sample, [*q, *dq, 1.0])  # the law sees the sample
            out[:] = tau

        result = guard.run(np.array(q, dtype=float), np.array(dq, dtype=float), None, law)
        return None if guard.fault else result

    assert np.array_equal(tick([1.0, 5.0], [-2.0, 3.0], [0.5, 1e6]), [0.5, 1e6])
    assert np.array_equal(tick([0.0, 0.0], [0.0, 0.0], [0.7, -1.0]), [0.5, -1.0])  # saturated
    assert guard.saturated == 1
    assert tick([1.0 + 1e-9, 0.0], [0.0, 0.0], [0.0, 0.0]) is None
    assert "q[0]" in (guard.fault_reason or "")
    # a one-sided range is checked on its side, to ~1e-6 of its span to the clamp (1e10)
    assert tick([0.0, -1e-5], [0.0, 0.0], [0.0, 0.0]) is None
    assert tick([0.0, 0.0], [0.0, -3.0 - 1e-9], [0.0, 0.0]) is None
    assert "dq[1]" in (guard.fault_reason or "")
    assert tick([0.0, 0.0], [0.0, 0.0], [np.nan, 0.0]) is None
    assert "torque" in (guard.fault_reason or "")
    assert np.array_equal(guard.last_command, [0.5, -1.0])
    status = guard.status("cartesian")
    assert (status.ticks, status.fault_count, status.saturation_count) == (6, 4, 1)


# -- out= and the sample's dtype (issue 13, item 10) ---------------------------------------------
def _read_only(shape: int) -> np.ndarray:
    arr = np.zeros(shape)
    arr.setflags(write=False)
    return arr


@pytest.mark.parametrize(
    ("label", "out"),
    [
        ("short", np.zeros(3)),
        ("long", np.zeros(17)),
        ("2-D", np.zeros((1, 16))),
        ("read-only", _read_only(16)),
        ("integer", np.zeros(16, dtype=np.int64)),
        ("float32", np.zeros(16, dtype=np.float32)),
        ("complex", np.zeros(16, dtype=complex)),
        ("list", [0.0] * 16),
        ("string", "out"),
    ],
)
def test_a_bad_out_faults_the_tick_and_is_never_written(
    planned: dict, make, label: str, out: object
) -> None:
    """A wrong-shape, read-only, integer or non-array ``out`` never raises, never truncates:
    the tick is rejected (the reason names ``out``) and the last safe command returned."""
    ctrl = make()
    good = ctrl.step(planned["q"], np.zeros(16))
    before = np.array(out, copy=True) if isinstance(out, np.ndarray) else None
    tau = ctrl.step(planned["q"], np.zeros(16), out=out)  # type: ignore[arg-type]
    assert isinstance(tau, np.ndarray) and tau.dtype == np.float64 and tau.shape == (16,)
    assert tau is not out
    assert np.array_equal(tau, good)
    assert ctrl.fault and (ctrl.fault_reason or "").startswith("out:")
    if before is not None:
        assert np.array_equal(out, before)  # untouched
    good_out = np.empty(16)
    assert ctrl.step(planned["q"], np.zeros(16), out=good_out) is good_out  # recovers
    assert not ctrl.fault
    np.testing.assert_allclose(good_out, good, rtol=0, atol=1e-14)  # a new out: NumPy path


def test_an_out_made_read_only_after_use_faults(planned: dict, make) -> None:
    ctrl = make()
    out = np.empty(16)
    ctrl.step(planned["q"], np.zeros(16), out=out)
    out.setflags(write=False)
    tau = ctrl.step(planned["q"], np.zeros(16), out=out)
    assert ctrl.fault and "out" in (ctrl.fault_reason or "")
    np.testing.assert_allclose(tau, out, rtol=0, atol=1e-14)  # out holds the previous tick


@pytest.mark.parametrize(
    "bad",
    ["complex", "complex_imag0", "complex_list", "strings", "bools", "objects", "bytes"],
)
def test_samples_that_are_not_real_numbers_fault(planned: dict, make, bad: str) -> None:
    """Complex (even with zero imaginary parts), numeric strings, booleans and objects are not
    samples: the tick faults without a ComplexWarning or any other warning."""
    import warnings

    ctrl = make()
    q = np.array(planned["q"])
    good = ctrl.step(q, np.zeros(16))
    sample: object = {
        "complex": q + 1e-3j,
        "complex_imag0": q.astype(complex),
        "complex_list": [complex(v) for v in q],
        "strings": np.array([str(v) for v in q]),
        "bools": np.ones(16, dtype=bool),
        "objects": np.array(list(q), dtype=object),
        "bytes": [str(v).encode() for v in q],
    }[bad]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tau = ctrl.step(sample, np.zeros(16))
        assert ctrl.fault and (ctrl.fault_reason or "").startswith("q:")
        assert np.array_equal(tau, good)
        ctrl.step(np.zeros(16), sample)
        assert ctrl.fault and (ctrl.fault_reason or "").startswith("dq:")


def test_real_samples_of_other_dtypes_are_accepted(planned: dict, make) -> None:
    ctrl = make()
    ref = ctrl.step(planned["q"], np.zeros(16))
    for q in (planned["q"].astype(np.float32), planned["q"].astype(">f8"), list(planned["q"])):
        tau = ctrl.step(q, np.zeros(16, dtype=np.int32))
        assert not ctrl.fault
        assert np.allclose(tau, ref, atol=1e-5)


def test_a_sample_whose_conversion_raises_faults(planned: dict, make) -> None:
    class Hostile:
        def __array__(self, *args: object, **kwargs: object) -> np.ndarray:
            raise RuntimeError("sensor bus down")

        def __len__(self) -> int:
            raise RuntimeError("sensor bus down")

    ctrl = make()
    tau = ctrl.step(Hostile(), np.zeros(16))
    assert ctrl.fault and "q" in (ctrl.fault_reason or "")
    assert np.all(np.isfinite(tau))


def test_a_bad_sample_with_an_out_made_read_only_faults(planned: dict, make) -> None:
    ctrl = make()
    out = np.empty(16)
    good = ctrl.step(planned["q"], np.zeros(16), out=out).copy()
    out.setflags(write=False)
    tau = ctrl.step(np.full(16, np.nan), np.zeros(16), out=out)
    assert ctrl.fault and np.array_equal(tau, good)


# -- the property: step() never raises, whatever it is fed ---------------------------------------
_FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
_ANY_SCALAR = st.one_of(
    _FLOATS,
    st.integers(),
    st.complex_numbers(),
    st.booleans(),
    st.text(max_size=4),
    st.none(),
)


def _samples(nv: int, lower: np.ndarray, upper: np.ndarray) -> st.SearchStrategy:
    inside = hnp.arrays(np.float64, nv, elements=st.floats(0.0, 1.0)).map(
        lambda u: lower + u * (upper - lower)
    )
    near = st.tuples(inside, st.integers(0, nv - 1), _FLOATS).map(
        lambda t: np.where(np.arange(nv) == t[1], t[2], t[0])
    )
    return st.one_of(
        inside,
        near,
        hnp.arrays(np.float64, nv, elements=_FLOATS),
        hnp.arrays(np.float64, hnp.array_shapes(max_dims=3, max_side=18), elements=_FLOATS),
        hnp.arrays(np.complex128, nv),
        hnp.arrays(st.sampled_from([np.float32, np.int32, np.int64, np.bool_]), nv),
        st.lists(_ANY_SCALAR, min_size=nv, max_size=nv),
        st.lists(st.lists(_FLOATS, max_size=3), max_size=4),
        st.lists(_FLOATS, max_size=nv + 2),
        _ANY_SCALAR,
        inside.map(lambda a: a.astype(">f8")),
        inside.map(lambda a: a.astype(str)),
        inside.map(list),
    )


def _outs(nv: int) -> st.SearchStrategy:
    return st.one_of(
        st.none(),
        st.just("buffer"),
        st.sampled_from(
            [np.empty(3), np.empty((1, nv)), np.zeros(nv, np.int64), np.zeros(nv, np.float32)]
        ),
        st.just([0.0] * nv),
        st.just("read-only"),
    )


@pytest.fixture(scope="module")
def fuzzed(allegro: Hand, planned: dict) -> dict:
    args = {"kp": 500.0, "kv": 5.0, "null_kp": 0.05, "null_kv": 0.002, "q_target": planned["q"]}
    return {
        (mode, backend): HandController(
            allegro, planned["x"], planned["f"], mode=mode, backend=backend, **args
        )
        for mode in ("cartesian", "joint")
        for backend in ("numba", "numpy")
    }


@pytest.mark.slow
@settings(
    max_examples=400,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],  # backend: fixed per test
)
@given(data=st.data())
def test_step_never_raises_and_returns_finite_torques_within_limits(
    allegro: Hand, fuzzed: dict, backend: str, data: st.DataObject
) -> None:
    import warnings

    nv, lim = allegro.nv, allegro.torque_limits
    mode = data.draw(st.sampled_from(["cartesian", "joint"]))
    ctrl = fuzzed[mode, backend]
    q = data.draw(_samples(nv, allegro.lower, allegro.upper), label="q")
    dq = data.draw(
        st.one_of(hnp.arrays(np.float64, nv, elements=st.floats(-1, 1)), _samples(nv, -lim, lim)),
        label="dq",
    )
    out = data.draw(_outs(nv), label="out")
    if isinstance(out, str):
        kind, out = out, np.empty(nv)
        if kind == "read-only":
            out.setflags(write=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning, no RuntimeWarning
        tau = ctrl.step(q, dq, out)
    assert isinstance(tau, np.ndarray) and tau.dtype == np.float64 and tau.shape == (nv,)
    assert np.all(np.isfinite(tau))
    assert np.all(np.abs(tau) <= lim)
    valid_out = isinstance(out, np.ndarray) and out.dtype == np.float64 and out.shape == (nv,)
    if out is not None and valid_out and out.flags.writeable:
        assert tau is out
    else:
        assert tau is not out
    if not ctrl.fault:
        assert np.array_equal(tau, ctrl.last_command)
