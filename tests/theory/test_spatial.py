"""Tests of handctrl.theory.spatial: skew, frames, grasp matrix, grasp stiffness, rotations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

import handctrl as hc
from handctrl.theory.spatial import (
    grasp_stiffness,
    matrix_to_quaternion,
    quaternion_to_matrix,
    rotation_matrix,
    rpy_to_matrix,
)


def _unit(rng, n):
    d = rng.normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def test_skew_is_the_cross_product(rng):
    a, b = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", hc.skew(a), b), np.cross(a, b), atol=1e-15)
    np.testing.assert_allclose(hc.skew(a[0]) @ b[0], np.cross(a[0], b[0]))


def test_tangent_basis_is_orthonormal_right_handed_and_deterministic(rng):
    n = np.vstack([_unit(rng, 200), [[0, 0, 1], [0, 0, -1], [1, 0, 0], [0, -1, 0]]])
    t1, t2 = hc.tangent_basis(n)
    R = hc.contact_frames(n)
    for i in range(len(n)):
        np.testing.assert_allclose(R[i].T @ R[i], np.eye(3), atol=1e-12)
        assert np.linalg.det(R[i]) == pytest.approx(1.0)
    np.testing.assert_allclose(np.cross(t1, t2), n, atol=1e-12)
    t1b, _ = hc.tangent_basis(n.copy())
    assert np.array_equal(t1, t1b)


def test_grasp_matrix_gives_the_wrench(rng):
    p, f = rng.normal(size=(4, 3)), rng.normal(size=(4, 3))
    G = hc.grasp_matrix(p)
    assert G.shape == (6, 12)
    np.testing.assert_allclose(G @ f.ravel(), np.r_[f.sum(0), np.cross(p, f).sum(0)], atol=1e-14)


def test_grasp_stiffness_is_the_sum_of_spring_congruences(rng):
    p = rng.normal(size=(5, 3))
    A = rng.normal(size=(5, 3, 3))
    W = A @ np.swapaxes(A, 1, 2)
    brute = np.zeros((6, 6))
    for i in range(5):
        Gi = np.hstack([np.eye(3), -hc.skew(p[i])])  # Δx_i = Δx + θ × ρ_i
        brute += Gi.T @ W[i] @ Gi
    np.testing.assert_allclose(grasp_stiffness(p, W), brute, atol=1e-12)
    w = rng.uniform(1.0, 3.0, 5)
    C = grasp_stiffness(p, w)
    np.testing.assert_allclose(C, grasp_stiffness(p, w[:, None, None] * np.eye(3)), atol=1e-13)
    # the rotational block is Σ w_i Ω(ρ_i)ᵀΩ(ρ_i) (eq. 65 about O)
    rot = sum(w[i] * hc.skew(p[i]).T @ hc.skew(p[i]) for i in range(5))
    np.testing.assert_allclose(C[3:, 3:], rot, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(theta=st.tuples(*[st.floats(-4.0, 4.0)] * 3), scale=st.sampled_from([1.0, 1e-3, 1e-7, 0.0]))
def test_rotation_matrix_is_the_matrix_exponential(theta, scale):
    v = scale * np.array(theta)
    np.testing.assert_allclose(rotation_matrix(v), expm(hc.skew(v)), atol=1e-13)


def test_rotations_agree_with_pinocchio(rng):
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)  # (x, y, z, w)
        R = quaternion_to_matrix(q)
        ref = pin.Quaternion(q[3], q[0], q[1], q[2]).toRotationMatrix()
        np.testing.assert_allclose(R, ref, atol=1e-14)
        back = matrix_to_quaternion(R)
        assert back[3] >= 0.0
        np.testing.assert_allclose(back, q if q[3] >= 0 else -q, atol=1e-13)
        rpy = rng.uniform(-3.0, 3.0, 3)
        np.testing.assert_allclose(rpy_to_matrix(rpy), pin.rpy.rpyToMatrix(*rpy), atol=1e-14)
    # a batch of quaternions, and the half-turns where Shepperd's branches switch
    qs = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])
    np.testing.assert_allclose(quaternion_to_matrix(qs)[0], np.diag([1.0, -1, -1]))
    for R in quaternion_to_matrix(qs):
        np.testing.assert_allclose(quaternion_to_matrix(matrix_to_quaternion(R)), R, atol=1e-15)


@pytest.mark.parametrize(
    ("call", "argument"),
    [
        (lambda: hc.tangent_basis([[0, 0, 0.0]]), "normals"),
        (lambda: hc.skew([1.0, 2.0]), "a"),
        (lambda: hc.skew([1.0, np.nan, 0.0]), "a"),
        (lambda: rotation_matrix([1.0, 2.0]), "rotation_vector"),
        (lambda: quaternion_to_matrix([0.0, 0.0, 1.0]), "quaternion"),
        (lambda: rpy_to_matrix(np.zeros(4)), "rpy"),
        (lambda: matrix_to_quaternion(np.eye(4)), "rotation"),
        (lambda: hc.grasp_matrix([[1.0, 2.0, "3"]]), "points"),
    ],
)
def test_bad_input(call, argument):
    with pytest.raises(hc.GraspError) as info:
        call()
    assert info.value.argument == argument


def test_torsion_matrix_columns_are_the_normal_couples():
    from handctrl.theory.spatial import torsion_matrix

    n = np.array([[1.0, 0, 0], [0, 0.6, 0.8]])
    T = torsion_matrix(n)
    assert T.shape == (6, 2)
    np.testing.assert_array_equal(T[:3], 0.0)
    np.testing.assert_array_equal(T[3:] @ [2.0, -1.0], 2.0 * n[0] - n[1])
