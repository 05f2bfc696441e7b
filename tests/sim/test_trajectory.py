"""The recorded response: slip events between samples, poses, deviations, the viewer."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl.shapes import Sphere
from handctrl.sim import Disturbance, simulate
from handctrl.theory import rotation_matrix
from tests.sim.cases import FN, A, paper_sphere


def test_slip_events_record_the_first_step_even_between_samples() -> None:
    g, f = paper_sphere()
    d = Disturbance(translation=[0.0, 0.0, 0.015], velocity=[0.0, 0.0, 0.3])
    every = simulate(g, d, 0.5, 1e-3, forces=f, kp=60.0, kv=2.0)
    sparse = simulate(g, d, 0.5, 1e-3, forces=f, kp=60.0, kv=2.0, record_every=37)
    assert every.slips == sparse.slips
    assert every.slipped
    for e in every.slips:
        assert every.cone_margins[e.step, e.contact] == e.margin < 0
        assert (every.cone_margins[: e.step, e.contact] >= -1e-9 * FN).all()
        assert e.time == pytest.approx(e.step * 1e-3)
    np.testing.assert_allclose(every.min_margins, every.cone_margins.min(axis=0))
    assert sparse.time[-1] == pytest.approx(0.5)
    assert np.all(np.isclose(sparse.time[:-1] / 1e-3 % 37, 0))
    np.testing.assert_allclose(
        sparse.positions, every.positions[np.round(sparse.time / 1e-3).astype(int)], atol=1e-15
    )


def test_trajectory_helpers() -> None:
    g, f = paper_sphere()
    d = Disturbance(translation=[0.001, 0, 0], rotation=[0, 0, 0.05])
    traj = simulate(g, d, 0.2, 1e-3, forces=f, kp=60.0, kv=5.0)
    T = traj.poses
    assert T.shape == (201, 4, 4)
    np.testing.assert_allclose(T[:, :3, :3], traj.rotations)
    np.testing.assert_allclose(T[:, :3, 3], traj.positions)
    np.testing.assert_allclose(T[:, 3], np.tile([0, 0, 0, 1.0], (201, 1)))
    x = traj.contact_positions
    want = np.linalg.norm(x - g.points, axis=2).max(axis=1)
    np.testing.assert_allclose(traj.deviation, want)
    moved = g.points @ rotation_matrix([0, 0, 0.05]).T + [0.001, 0, 0]
    assert traj.deviation[0] == pytest.approx(np.linalg.norm(moved - g.points, axis=1).max())
    assert traj.rotation_angles[0] == pytest.approx(0.05)
    assert traj.max_deviation == traj.deviation.max()


def test_animate_a_trajectory_in_the_viewer() -> None:
    from handctrl.viewer.grasp_viewer import GraspViewer

    g, f = paper_sphere()
    traj = simulate(
        g, Disturbance(rotation=[0, 0, 0.1]), 1.0, 1e-3, forces=f, kp=60.0, kv=5.0, record_every=50
    )
    viewer = GraspViewer()
    viewer.show_object(Sphere(A))
    viewer.show_contacts(g.points, g.normals, g.mu, f)
    viewer.animate(traj.time, traj.poses, forces=traj.contact_forces)
    assert "set_animation" in viewer.html()


def test_a_disturbance_is_a_read_only_value() -> None:
    """Disturbances compare and hash by value; their vectors are read-only (a shared
    disturbance cannot change under a run). scipy 1.17's Rotation.from_rotvec rejects read-only
    buffers (a scipy regression): a copy, or rotation_matrix, serves it (issue 13)."""
    from scipy.spatial.transform import Rotation

    a = Disturbance(translation=[1e-3, 0, 0], rotation=[0.1, -0.2, 0.3])
    b = Disturbance(translation=(1e-3, 0.0, 0.0), rotation=np.array([0.1, -0.2, 0.3]))
    assert a == b and hash(a) == hash(b) and len({a, b, Disturbance()}) == 2
    assert a != Disturbance(rotation=[0.1, -0.2, 0.3]) and a != "a"
    for v in (a.translation, a.rotation, a.velocity, a.angular_velocity):
        assert not v.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            v[0] = 1.0
    np.testing.assert_allclose(a.rotation_matrix, rotation_matrix(a.rotation), atol=0.0)
    R = Rotation.from_rotvec(np.array(a.rotation)).as_matrix()
    np.testing.assert_allclose(a.rotation_matrix, R, atol=1e-15)
