"""The object as a rigid body: contact forces, the initial pose, the run's arguments."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from handctrl.errors import GraspError
from handctrl.sim import Disturbance, ObjectModel, contact_forces, resolve_inputs, simulate
from handctrl.sim.rigid_body import MAX_STEPS, step_count
from handctrl.theory import cone_margin, quaternion_to_matrix
from tests.sim.cases import paper_sphere, random_unstable


def test_contact_forces_against_a_per_contact_loop() -> None:
    g, f = random_unstable(0)
    rng = np.random.default_rng(1)
    kp, kv = rng.uniform(50, 150, 4), rng.uniform(1, 5, 4)
    p = rng.normal(size=(6, 3)) * 1e-3
    R = Rotation.from_rotvec(rng.normal(size=(6, 3)) * 0.1).as_matrix()
    v, om = rng.normal(size=(6, 3)) * 0.01, rng.normal(size=(6, 3))
    F, margins = contact_forces(g, p, R, v, om, forces=f, kp=kp, kv=kv)
    for t in range(6):
        for i in range(4):
            x = p[t] + R[t] @ g.points[i]
            xdot = v[t] + np.cross(om[t], R[t] @ g.points[i])
            want = f[i] - kp[i] * (x - g.points[i]) - kv[i] * xdot
            np.testing.assert_allclose(F[t, i], want, atol=1e-12)
        np.testing.assert_allclose(
            margins[t], cone_margin(F[t], g.normals @ R[t].T, g.mu), atol=1e-12
        )


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3))
def test_the_initial_rotation_is_rodrigues(v: list[float]) -> None:
    """A Disturbance's rotation vector starts the object at exp(Ω(θ)) (scipy's rotvec)."""
    g, f = paper_sphere()
    traj = simulate(g, Disturbance(rotation=v), 1e-3, 1e-3, forces=f, kp=0.0)
    np.testing.assert_allclose(traj.rotations[0], Rotation.from_rotvec(v).as_matrix(), atol=1e-14)


def test_the_initial_state_is_the_disturbance_in_principal_axes() -> None:
    """ObjectModel.initial_state: p, the (x, y, z, w) quaternion of R·Q (Q the principal axes),
    v and the body angular velocity (R Q)ᵀ ω."""
    g, f = random_unstable(1)
    turn = Rotation.from_rotvec([0.4, -0.3, 0.8]).as_matrix()
    assert g.inertia is not None
    model = ObjectModel(
        resolve_inputs(g.replace(inertia=turn @ g.inertia @ turn.T), forces=f, kp=1.0)
    )
    d = Disturbance(
        translation=[1e-3, 2e-3, -1e-3],
        rotation=[0.2, -0.1, 0.3],
        velocity=[0.1, 0.0, -0.2],
        angular_velocity=[1.0, -2.0, 0.5],
    )
    s = np.array(model.initial_state(d))
    Rb = Rotation.from_rotvec(np.array(d.rotation)).as_matrix() @ model.Q  # scipy: writable
    np.testing.assert_allclose(model.Q.T @ model.Q, np.eye(3), atol=1e-14)
    assert np.linalg.det(model.Q) == pytest.approx(1.0)
    np.testing.assert_allclose(s[0:3], d.translation)
    np.testing.assert_allclose(quaternion_to_matrix(s[3:7]), Rb, atol=1e-14)
    want = Rotation.from_matrix(Rb).as_quat(canonical=True)  # (x, y, z, w), w >= 0
    np.testing.assert_allclose(s[3:7], want, atol=1e-14)
    np.testing.assert_allclose(s[7:10], d.velocity)
    np.testing.assert_allclose(s[10:13], Rb.T @ d.angular_velocity, atol=1e-14)


def test_bad_run_arguments_name_the_argument() -> None:
    g, f = paper_sphere()
    cases = [
        ({"forces": f, "kp": 1.0, "dt": 0.0}, "dt"),
        ({"forces": f, "kp": 1.0, "record_every": 0}, "record_every"),
        ({"forces": f, "kp": 1.0, "gravity": np.zeros(3)}, "gravity"),
    ]
    for kwargs, argument in cases:
        with pytest.raises(GraspError) as err:
            simulate(g, Disturbance(), 0.01, **kwargs)  # type: ignore[arg-type]
        assert err.value.argument == argument
    with pytest.raises(GraspError) as err:
        simulate(g, Disturbance(), 0.0, forces=f, kp=1.0)
    assert err.value.argument == "duration"
    with pytest.raises(GraspError) as err:
        Disturbance(translation=[1.0, 2.0])
    assert err.value.argument == "translation"
    with pytest.raises(GraspError) as err:
        simulate(g, "none", 0.01, forces=f, kp=1.0)  # type: ignore[arg-type]
    assert err.value.argument == "disturbance"
    with pytest.raises(GraspError) as err:
        contact_forces(g, np.zeros((2, 3)), np.eye(3)[None], forces=f, kp=1.0)
    assert err.value.argument == "rotations"


@pytest.mark.parametrize(
    ("duration", "dt", "argument"),
    [
        (1.0, 1e-300, "dt"),  # ran without bound
        (1e12, 1e-12, "dt"),  # duration / dt overflows to inf: was an OverflowError
        (1e12, 1e-3, "dt"),
        (1e-4, 1e-3, "duration"),  # less than one step
    ],
)
def test_a_step_count_beyond_the_limit_is_refused(
    duration: float, dt: float, argument: str
) -> None:
    g, f = paper_sphere()
    with pytest.raises(GraspError) as err:
        simulate(g, Disturbance(), duration, dt, forces=f, kp=1.0)
    assert err.value.argument == argument
    assert step_count(1.0, 1e-3) == 1000 and step_count(MAX_STEPS * 1e-3, 1e-3) == MAX_STEPS


def test_too_many_recorded_samples_are_refused_before_the_run() -> None:
    g, f = paper_sphere()
    with pytest.raises(GraspError, match="record every") as err:
        simulate(g, Disturbance(), 5000.0, 1e-3, forces=f, kp=1.0)
    assert err.value.argument == "record_every"
