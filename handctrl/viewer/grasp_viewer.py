r"""Look at a grasp in the browser: hand, object, contacts, friction cones, forces, stiffness axes.

:class:`GraspViewer` draws on meshcat. Everything is given in one frame, the palm/world frame.
The scene is recorded in-process, so a viewer needs neither a server nor a browser:
:meth:`GraspViewer.save_html` writes a self-contained page (meshcat's JavaScript inlined, works
offline). With ``live=True`` (or ``zmq_url=``) every command is also sent to a meshcat server for
an interactive view at :attr:`GraspViewer.url`.

Drawing conventions
-------------------
- **Force arrows start at the contact point** and show f_i, the force of finger i on the object,
  as a vector applied there: from :math:`p_i` to :math:`p_i + s f_i`, with s the force scale
  [m/N] given in the legend ("1 N = 2 cm", with the range of the forces and of the arrows).
  By default s is the round 1-2-5 value that draws the *smallest* force at least 1 cm long
  (:func:`force_scale`; unless the largest would exceed 8 cm). Pushing forces point into the
  object (drawn translucent); arrows are drawn over the scene (no depth test), so an arrow
  inside the object or behind a fingertip stays visible, and an arrow shorter than its head is a
  flat head of full width.
- **Friction cones** are the cones of admissible forces drawn at the same place: apex at the
  contact, axis along the inward normal n_i, half-angle :math:`\arctan\mu_i`. A force satisfies
  Coulomb's law :math:`|n_i\times f_i| \le \mu_i f_i\cdot n_i` (eq. 46) exactly when its arrow
  lies inside its cone.
- **Cone colour** is set by the relative true-cone margin :math:`m_i/|f_i|`, with
  :math:`m_i` = :func:`handctrl.cone_margin` (inside the cone it equals
  :math:`\sin(\arctan\mu_i - \beta_i)`, β_i the angle between f_i and n_i): green when
  :math:`\ge` ``near``, yellow in [0, ``near``), red outside; grey without a force.
- **Stiffness axes** are the eigenvectors of sym K (eq. 3) drawn through the stiffness centre
  ρ_s (eq. 66), each :math:`|\lambda_j| \cdot` (stiffness scale) long on both sides; blue for
  λ_j ≥ 0 (stable about that axis), red for λ_j < 0. A planar grasp (``planar=True``, the
  object's xy plane) is judged by L ≥ 0 alone (eq. 18): the axis normal to the plane is drawn
  with length L in blue or red, the two out-of-plane axes in grey, and the legend states L —
  never a 3-D least eigenvalue beside a planar verdict.
- A status label (stable / stabilized by k_p / no compatible gain / ...) and the legend are an
  HTML overlay of the exported page.

Scene paths: ``/handctrl/hand`` (Pinocchio's meshes under ``visuals/``), ``/handctrl/body`` (moves
with the object in :meth:`~GraspViewer.animate`) holding ``object``, ``contacts/<i>``,
``cones/<i>``, ``forces/<i>`` and ``stiffness/{axis_<j>,center}``.

Module layout: the scene itself (hand and object meshes, camera, status, legend, export) is
:class:`~handctrl.viewer.scene.MeshcatScene`, the base class of :class:`GraspViewer`; the meshcat
nodes are drawn by :mod:`~handctrl.viewer.nodes` from the unit meshes of
:mod:`~handctrl.viewer.meshes`, and the animation's keyframes built by
:mod:`~handctrl.viewer.animation`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from handctrl._validation import (
    FloatArray,
    as_bool,
    as_int,
    as_per_contact,
    as_scalar,
    as_unit_vectors,
    as_vector3,
    as_vectors,
    same_shape,
)
from handctrl.shapes import Shape
from handctrl.theory.friction import cone_margin
from handctrl.theory.stability import (
    StabilityReport,
    analyze_stability,
    modified_forces,
    stiffness_center,
)
from handctrl.viewer.animation import DrawnContacts, check_animation, keyframes
from handctrl.viewer.nodes import (
    BLUE,
    GREEN,
    GREY,
    GROUPS,
    RED,
    YELLOW,
    draw_arrows,
    draw_contacts,
    draw_stiffness,
)
from handctrl.viewer.scene import MeshcatScene, length_label, nice_scale, nice_scale_above

__all__ = ["ContactsShown", "GraspViewer", "cone_colors", "force_scale"]

_RELATIVE_TOL = 1e-9  # margins above -tol·|f| count as inside (rounding of planned forces)


class ContactsShown(NamedTuple):
    """What :meth:`GraspViewer.show_contacts` drew."""

    margins: FloatArray | None  #: (n,) true-cone margins [N] (None without forces)
    relative: FloatArray | None  #: (n,) margins / |f_i| (sin of the angular distance inside)
    colors: tuple[int, ...]  #: (n,) cone colours, 0xRRGGBB
    force_scale: float | None  #: [m/N] arrow length per newton
    cone_length: float  #: [m] drawn height of the cones


def cone_colors(
    forces: ArrayLike, normals: ArrayLike, mu: ArrayLike, *, near: float = 0.1
) -> tuple[FloatArray, FloatArray, tuple[int, ...]]:
    r"""Margins, relative margins and colours of forces in their friction cones.

    Returns ``(m, m / |f|, colours)`` with m = :func:`handctrl.cone_margin` [N]; a colour is green
    (relative margin ≥ ``near``), yellow ([0, near); a zero force is yellow) or red (outside).
    """
    margins = cone_margin(forces, normals, mu)
    near = as_scalar("near", near, minimum=0.0)
    size = np.linalg.norm(np.asarray(forces, dtype=float), axis=1)
    relative = np.divide(margins, size, out=np.zeros_like(margins), where=size > 0.0)
    colors = tuple(
        RED if r < -_RELATIVE_TOL else YELLOW if r < near or s == 0.0 else GREEN
        for r, s in zip(relative, size, strict=True)
    )
    return margins, relative, colors


def force_scale(
    forces: ArrayLike,
    scale: float | None = None,
    *,
    min_length: float = 0.01,
    max_length: float = 0.08,
) -> float:
    r"""The arrow length per newton [m/N] of a set of forces (n, 3) [N].

    ``scale`` if given; else the smallest 1-2-5 × 10^k value that draws the *smallest* non-zero
    force at least ``min_length`` [m] long, so that every arrow is readable — unless that draws
    the largest longer than ``max_length``, when the largest 1-2-5 value that keeps it within
    ``max_length`` is used (forces spread over more than ``max_length/min_length``: the smallest
    arrows are then shorter). 1 cm/N when every force is zero.
    """
    if scale is not None:
        return as_scalar("scale", scale, minimum=0.0, strict=True)
    size = np.linalg.norm(as_vectors("forces", forces), axis=1)
    min_length = as_scalar("min_length", min_length, minimum=0.0, strict=True)
    max_length = as_scalar("max_length", max_length, minimum=min_length)
    nonzero = size[size > 0.0]
    if nonzero.size == 0:
        return 0.01
    smallest, biggest = float(nonzero.min()), float(nonzero.max())
    value = nice_scale_above(min_length / smallest)
    if value * biggest > max_length * (1.0 + 1e-12):
        value = nice_scale(max_length / biggest)
    return value


def _num(x: float) -> str:
    """``x`` to 3 significant digits, without a sign on zero."""
    return f"{x + 0.0:.3g}"


def _drawn_axes(report: StabilityReport) -> tuple[FloatArray, FloatArray, tuple[int, ...]]:
    """Eigenvalues (3,), unit axes as columns (3, 3) (object frame) and colours of the drawn
    stiffness axes: those of sym K coloured by sign; planar: the in-plane rotation axis e_z with
    L (= K_zz, an eigenvalue of K when every ρ_i, f_i lies in the plane) and the eigen-axes of
    the xy block in grey.
    """
    tol = report.tol * report.scale
    if not report.planar:
        lam = report.eigenvalues
        return lam, report.eigenvectors, tuple(BLUE if x >= -tol else RED for x in lam)
    K = report.eigenvectors @ np.diag(report.eigenvalues) @ report.eigenvectors.T  # sym K
    w, V = np.linalg.eigh(K[:2, :2])
    U = np.zeros((3, 3))
    U[:2, :2], U[2, 2] = V, 1.0
    lam = np.array([w[0], w[1], report.L])
    return lam, U, (GREY, GREY, BLUE if report.L >= -tol else RED)


class GraspViewer(MeshcatScene):
    r"""A meshcat scene of one grasp, exported as a self-contained HTML page.

    Parameters
    ----------
    hand
        Anything with ``.model`` (``pinocchio.Model``) and ``.visual_model``
        (``pinocchio.GeometryModel``), e.g. :class:`handctrl.Hand`; ``None`` for a bare grasp.
    live
        Also start a meshcat server (a subprocess, ~0.2 s) and stream the scene to it.
    zmq_url
        Stream to an already running meshcat server instead (``meshcat-server`` prints its URL).
    title
        Title of the exported page.
    view_direction
        Direction from the scene centre to the camera for automatic framing (world frame).
    camera
        A named view: ``"front"``, ``"side"``, ``"top"`` or ``"iso"`` (world frame,
        :func:`~handctrl.viewer.view_direction`); not together with ``view_direction``.
    azimuth, elevation
        Angles of the view [deg] (override the named view's).

    Notes
    -----
    Use it as a context manager (or call :meth:`close`) so a live server is stopped. The status
    label and the legend are part of the exported page only; a live meshcat tab shows the 3-D
    scene (``handctrl view --open`` can simply open the saved page instead).
    """

    _contacts: DrawnContacts | None = None  # what show_contacts drew, for animate

    # -- contacts, cones, forces, stiffness ---------------------------------------------------
    def show_contacts(
        self,
        points: ArrayLike,
        normals: ArrayLike,
        mu: ArrayLike,
        forces: ArrayLike | None = None,
        *,
        scale: float | None = None,
        cone_length: float | None = None,
        near: float = 0.1,
        point_radius: float = 0.0025,
        min_arrow_length: float = 0.01,
        arrow_length: float = 0.08,
    ) -> ContactsShown:
        r"""Draw contact points, friction cones and (optionally) the force arrows.

        Parameters
        ----------
        points, normals
            Contact points (n, 3) [m] and inward unit normals (n, 3), world frame.
        mu
            Friction coefficients, scalar or (n,).
        forces
            Forces of the fingers on the object (n, 3) [N], or ``None`` (grey cones, no arrows).
        scale
            Arrow length per newton [m/N]; by default the 1-2-5 value of :func:`force_scale`
            that draws the smallest force at least ``min_arrow_length`` [m] long (the largest
            at most ``arrow_length``). Shown in the legend with the range of the forces.
        cone_length
            Drawn height of the cones [m]; default 1.15 × the median arrow (at least 1 cm; 2 cm
            without forces).
        near
            Relative margin below which a cone turns yellow (see :func:`cone_colors`).
        """
        p = as_vectors("points", points)
        n = as_unit_vectors("normals", normals)
        same_shape("points", p, "normals", n)
        m = as_per_contact("mu", mu, p.shape[0])
        point_radius = as_scalar("point_radius", point_radius, minimum=0.0, strict=True)
        near = as_scalar("near", near, minimum=0.0)
        f: FloatArray | None = None
        margins: FloatArray | None = None
        relative: FloatArray | None = None
        colors = (GREY,) * p.shape[0]
        default_cone = 0.02
        if forces is not None:
            f = as_vectors("forces", forces)
            same_shape("points", p, "forces", f)
            margins, relative, colors = cone_colors(f, n, m, near=near)
            scale = force_scale(f, scale, min_length=min_arrow_length, max_length=arrow_length)
            default_cone = max(1.15 * scale * float(np.median(np.linalg.norm(f, axis=1))), 0.01)
        length = (
            default_cone
            if cone_length is None
            else as_scalar("cone_length", cone_length, minimum=0.0, strict=True)
        )
        for group in ("contacts", "cones", "forces"):
            self._vis[GROUPS[group]].delete()
        draw_contacts(self._vis, p, n, m, colors, length, point_radius)
        extent = [p, p + length * n]
        if f is not None and scale is not None:
            draw_arrows(self._vis, p, n, f, colors, scale)
            extent.append(p + scale * f)
            size = np.linalg.norm(f, axis=1)
            self._legend["forces"] = (
                f"finger forces on the object, drawn from the contact: {length_label(scale, 'N')}"
                f" ({size.min():.3g}–{size.max():.3g} N: arrows {100 * scale * size.min():.2g}–"
                f"{100 * scale * size.max():.2g} cm)"
            )
        else:
            self._legend.pop("forces", None)
        self._legend["cones"] = (
            f"friction cones (apex at the contact, half-angle atan μ): "
            f"green inside, yellow within {near:g}·|f| of the boundary, "
            f"red outside"
        )
        self._contacts = DrawnContacts(p, n, colors, scale)
        self._extent["contacts"] = np.vstack(extent)
        self._update_camera()
        return ContactsShown(margins, relative, colors, scale, length)

    def show_stiffness(
        self,
        points: ArrayLike,
        forces: ArrayLike,
        weights: ArrayLike | None = None,
        *,
        kp: float | None = None,
        origin: ArrayLike | None = None,
        scale: float | None = None,
        axis_length: float = 0.03,
        planar: bool = False,
    ) -> StabilityReport:
        r"""Draw the principal axes of K (eq. 3) at the stiffness centre ρ_s (eq. 66).

        Parameters
        ----------
        points, forces
            Contact points (n, 3) [m] (world frame) and finger forces (n, 3) [N].
        weights
            Relative finger stiffnesses w_i > 0 (scalar or (n,)); they place ρ_s.
        kp
            If given, draw the stabilized stiffness: K of the modified forces
            :math:`f_i + k_{pi}(\rho_i - \rho_s)` with :math:`k_{pi} = k_p w_i` (eqs. 65–68).
        origin
            The object's centre of mass O in the world frame [m]; default: the position of the
            object drawn by :meth:`show_object` (the world origin if none).
        scale
            Drawn half-length per unit eigenvalue [m per N·m/rad]; default a 1-2-5 value that
            makes the largest half-axis at most ``axis_length``.
        planar
            The in-plane problem of the object's xy plane (the object drawn by
            :meth:`show_object` gives the plane; the world's xy plane if none): the verdict is
            L ≥ 0 (rotation about the plane's normal, eq. 18), that axis is drawn blue/red with
            length L, the two out-of-plane axes grey (not judged).

        Returns
        -------
        The :class:`~handctrl.StabilityReport` of the drawn tensor, computed in the object's
        frame (K is frame-covariant: the eigenvalues are those of the world-frame tensor).
        """
        p = as_vectors("points", points)
        f = as_vectors("forces", forces)
        same_shape("points", p, "forces", f)
        planar = as_bool("planar", planar)
        o = self._object_pose[:3, 3] if origin is None else as_vector3("origin", origin)
        R = self._object_pose[:3, :3]  # object axes in the world frame
        rho, f_obj = (p - o) @ R, f @ R  # ρ_i and f_i in the object frame
        w = (
            np.ones(p.shape[0])
            if weights is None
            else as_per_contact("weights", weights, p.shape[0], minimum=0.0, strict=True)
        )
        if kp is not None:
            k_p = as_scalar("kp", kp, minimum=0.0, strict=True)
            f_obj = modified_forces(rho, f_obj, k_p * w)
        report = analyze_stability(rho, f_obj, planar=planar)
        center = R @ stiffness_center(rho, w) + o
        lam, U, colors = _drawn_axes(report)
        biggest = float(np.max(np.abs(lam)))
        if scale is None:
            axis_length = as_scalar("axis_length", axis_length, minimum=0.0, strict=True)
            scale = nice_scale(axis_length / biggest) if biggest > 0.0 else 1.0
        scale = as_scalar("scale", scale, minimum=0.0, strict=True)
        draw_stiffness(self._vis, center, lam, R @ U, scale, colors)
        which = "stabilized K (finger springs)" if kp is not None else "K"
        key = (
            "blue L ≥ 0 (about the plane's normal), red L < 0, grey out of the plane (not judged)"
            if planar
            else "blue λ ≥ 0, red λ < 0"
        )
        self._legend["stiffness"] = (
            f"principal axes of {which} at the stiffness centre: "
            f"{length_label(scale, 'N·m/rad')}; {key}"
        )
        return report

    # -- convenience -----------------------------------------------------------------------
    def show_grasp(
        self,
        points: ArrayLike,
        normals: ArrayLike,
        mu: ArrayLike,
        forces: ArrayLike,
        *,
        shape: Shape | None = None,
        transform_object_to_world: Any = None,
        q: ArrayLike | None = None,
        weights: ArrayLike | None = None,
        kp: float | None = None,
        status: str | None = None,
        status_kind: str = "info",
        scale: float | None = None,
        planar: bool = False,
    ) -> StabilityReport:
        """Hand (if ``q``), object (if ``shape``), contacts, cones, forces and stiffness axes.

        Everything is in the world frame; the object's centre of mass O (for K and ρ_s) is the
        position of ``transform_object_to_world`` (or of the last drawn object, else the origin).
        ``planar`` judges the in-plane problem of the object's xy plane (L ≥ 0, eq. 18), as
        :meth:`show_stiffness` does.

        The status label is ``status`` if given, otherwise the verdict: "stable", "stabilized
        by k_p = … N/m" (when ``kp`` makes the modified K ⪰ 0) or "unstable". The legend's
        verdict line states the least stiffness of the drawn tensor (with ``planar``: the
        in-plane stiffness L), so it always has the sign of the label. Returns the report of the
        forces as planned (without finger springs).
        """
        if q is not None:
            self.show_hand(q)
        if shape is not None:
            self.show_object(shape, transform_object_to_world)
        shown = self.show_contacts(points, normals, mu, forces, scale=scale)
        plain = self.show_stiffness(points, forces, weights, planar=planar)
        drawn = (
            plain
            if kp is None
            else self.show_stiffness(points, forces, weights, kp=kp, planar=planar)
        )
        if status is None:
            if plain.stable:
                status, status_kind = "stable", "stable"
            elif kp is not None and drawn.stable:
                status, status_kind = f"stabilized by k_p = {float(kp):.4g} N/m", "stabilized"
            else:
                status, status_kind = "unstable", "unstable"
        what = "in-plane stiffness L =" if planar else "least stiffness"
        detail = f"{what} {_num(_stated(drawn))} N·m/rad"
        if kp is not None:
            detail += f" with the finger springs (the planned forces alone: {_num(_stated(plain))})"
        outside = [i for i, c in enumerate(shown.colors) if c == RED]
        if outside:
            detail += f"; contacts {outside} outside their friction cones"
        self._legend["verdict"] = detail
        self.set_status(status, status_kind)
        return plain

    def animate(
        self,
        times: ArrayLike,
        poses: ArrayLike,
        forces: ArrayLike | None = None,
        *,
        play: bool = True,
        repetitions: int = 1,
        speed: float = 1.0,
    ) -> None:
        r"""Animate the object's response: poses (k, 4, 4) of the object at ``times`` (k,) [s].

        Everything attached to the object (mesh, contacts, cones, arrows, stiffness axes) moves
        rigidly with it; ``forces`` (k, n, 3) [N] (world frame) also animates the arrows of the
        n contacts drawn by :meth:`show_contacts`. ``speed`` < 1 plays in slow motion. The
        animation is part of the exported page (meshcat's Animations panel replays it).
        """
        t, P, F, speed = check_animation(times, poses, forces, speed, self._contacts)
        anim = keyframes(self._vis, t, P, F, self._object_pose, self._contacts, speed)
        self._vis.set_animation(
            anim,
            play=as_bool("play", play),
            repetitions=as_int("repetitions", repetitions, minimum=1),
        )
        self._legend["animation"] = f"animation: {t[-1] - t[0]:.3g} s in {t.shape[0]} poses" + (
            f" at {speed:g}× speed" if speed != 1.0 else ""
        )


def _stated(report: StabilityReport) -> float:
    """The least stiffness a legend states: the report's margin, 0 within the certificate's
    tolerance (a neutral direction, e.g. a pinch's spin about its axis, is not negative).
    """
    margin = float(report.margin)
    return 0.0 if abs(margin) <= report.tol * report.scale else margin
