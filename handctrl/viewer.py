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
  [m/N] given in the legend ("1 N = 1 cm"). Pushing forces point into the object (which is drawn
  translucent), so neither arrows nor cones hide inside the fingertips.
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
  λ_j ≥ 0 (stable about that axis), red for λ_j < 0.
- A status label (stable / stabilised by k_p / no compatible gain / ...) and the legend are an
  HTML overlay of the exported page.

Scene paths: ``/handctrl/hand`` (Pinocchio's meshes under ``visuals/``), ``/handctrl/body`` (moves
with the object in :meth:`~GraspViewer.animate`) holding ``object``, ``contacts/<i>``,
``cones/<i>``, ``forces/<i>`` and ``stiffness/{axis_<j>,center}``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, NamedTuple

import meshcat
import numpy as np
from meshcat.animation import Animation

from . import _viewer_geometry as vg
from ._meshcat_page import SceneRecorder, render_page, start_server, stop_server
from ._validation import (
    FloatArray,
    as_float_array,
    as_per_contact,
    as_scalar,
    as_unit_vectors,
    as_vector3,
    as_vectors,
    same_shape,
)
from ._viewer_draw import BODY, GROUPS, draw_arrows, draw_contacts, draw_stiffness, point_camera
from ._viewer_draw import material as _material
from ._viewer_draw import mesh as _mesh
from .errors import GraspError
from .geometry import cone_margin
from .stability import StabilityReport, analyze_stability, modified_forces, stiffness_center

__all__ = ["STATUS_KINDS", "ContactsShown", "GraspViewer", "cone_colors"]

#: Kinds of status label (they choose its colour).
STATUS_KINDS = ("stable", "stabilized", "unstable", "info")

_FOV = np.deg2rad(75.0)  # meshcat's default camera: vertical field of view
OBJECT_COLOR = 0x9FB4CC  # light steel blue: the cone colours stay readable
_RELATIVE_TOL = 1e-9  # margins above -tol·|f| count as inside (rounding of planned forces)


class ContactsShown(NamedTuple):
    """What :meth:`GraspViewer.show_contacts` drew."""

    margins: FloatArray | None  #: (n,) true-cone margins [N] (None without forces)
    relative: FloatArray | None  #: (n,) margins / |f_i| (sin of the angular distance inside)
    colors: tuple[int, ...]  #: (n,) cone colours, 0xRRGGBB
    force_scale: float | None  #: [m/N] arrow length per newton
    cone_length: float  #: [m] drawn height of the cones


def cone_colors(
    forces: Any, normals: Any, mu: Any, *, near: float = 0.1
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
        vg.RED if r < -_RELATIVE_TOL else vg.YELLOW if r < near or s == 0.0 else vg.GREEN
        for r, s in zip(relative, size, strict=True)
    )
    return margins, relative, colors


def _bad(argument: str, message: str, expected: str, received: str) -> GraspError:
    return GraspError(
        f"{argument}: {message}", argument=argument, expected=expected, received=received
    )


class GraspViewer:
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

    Use it as a context manager (or call :meth:`close`) so a live server is stopped. The status
    label and the legend are part of the exported page only; a live meshcat tab shows the 3-D
    scene (``handctrl view --open`` can simply open the saved page instead).
    """

    def __init__(
        self,
        hand: Any = None,
        *,
        live: bool = False,
        zmq_url: str | None = None,
        title: str = "handctrl grasp",
        view_direction: Any = (1.0, -1.0, 0.3),
    ) -> None:
        if hand is not None and not (hasattr(hand, "model") and hasattr(hand, "visual_model")):
            raise _bad(
                "hand",
                "expected an object with .model and .visual_model (e.g. handctrl.Hand)",
                "object with .model, .visual_model",
                type(hand).__name__,
            )
        direction = as_vector3("view_direction", view_direction)
        if not np.linalg.norm(direction) > 0.0:
            raise _bad(
                "view_direction", "expected a non-zero vector", "non-zero 3-vector", "zero vector"
            )
        self._view_direction = direction / np.linalg.norm(direction)
        self._hand = hand
        self._hand_viz: Any = None
        self._live = start_server(zmq_url) if (live or zmq_url is not None) else None
        self._recorder = SceneRecorder(self._live)
        self._vis = meshcat.Visualizer(window=self._recorder)
        self.title = title
        self._status = ("", "info")
        self._legend: dict[str, str] = {}
        self._camera: tuple[FloatArray, FloatArray] | None = None
        self._extent: dict[str, FloatArray] = {}  # world points per group, for auto framing
        self._object_pose = np.eye(4)
        self._contacts: dict[str, Any] | None = None
        self._vis["/Background"].set_property("top_color", [0.98, 0.98, 0.98])
        self._vis["/Background"].set_property("bottom_color", [0.80, 0.82, 0.86])
        self._vis["/Grid"].set_property("visible", False)
        self._vis["/Axes"].set_property("visible", False)

    # -- lifetime --------------------------------------------------------------------------
    def close(self) -> None:
        """Stop the live meshcat server (if this viewer started one). Safe to call twice."""
        if self._live is not None:
            stop_server(self._live)
            self._live = None
            self._recorder.live = None

    def __enter__(self) -> GraspViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def url(self) -> str | None:
        """The live viewer's address (``None`` when the scene is only recorded)."""
        return None if self._live is None else str(self._live.web_url)

    @property
    def visualizer(self) -> meshcat.Visualizer:
        """The underlying ``meshcat.Visualizer`` (its commands are recorded too)."""
        return self._vis

    # -- low-level drawing -----------------------------------------------------------------
    def show_hand(self, q: Any, *, transform_hand_to_world: Any = None) -> None:
        """Draw the hand's visual meshes at joint configuration ``q`` (shape (nq,)) [rad]."""
        if self._hand is None:
            raise _bad(
                "hand", "this viewer was created without a hand", "GraspViewer(hand, ...)", "None"
            )
        model = self._hand.model
        q = as_float_array("q", q, ndim=1)
        if q.shape != (model.nq,):
            raise _bad(
                "q",
                f"expected shape ({model.nq},), got shape {q.shape}",
                f"({model.nq},)",
                f"{q.shape}",
            )
        T = (
            np.eye(4)
            if transform_hand_to_world is None
            else vg.as_transform("transform_hand_to_world", transform_hand_to_world)
        )
        if self._hand_viz is None:
            from pinocchio.visualize import MeshcatVisualizer

            viz = MeshcatVisualizer(model, None, self._hand.visual_model)
            viz.initViewer(viewer=self._vis)
            viz.loadViewerModel(rootNodeName=GROUPS["hand"])
            self._hand_viz = viz
        self._hand_viz.display(q)
        self._vis[GROUPS["hand"]].set_transform(T)
        origins = np.array([M.translation for M in self._hand_viz.visual_data.oMg])
        self._extent["hand"] = origins @ T[:3, :3].T + T[:3, 3]
        self._update_camera()

    def show_object(
        self,
        shape: Any,
        transform_object_to_world: Any = None,
        *,
        color: int = OBJECT_COLOR,
        opacity: float = 0.4,
        resolution: int = 48,
    ) -> None:
        """Draw ``shape.mesh()`` at ``transform_object_to_world`` (4×4; identity by default).

        The object is translucent by default so the stiffness axes inside it stay visible.
        """
        T = (
            np.eye(4)
            if transform_object_to_world is None
            else vg.as_transform("transform_object_to_world", transform_object_to_world)
        )
        opacity = as_scalar("opacity", opacity, minimum=0.0)
        if opacity > 1.0:
            raise _bad(
                "opacity", f"expected a value in [0, 1], got {opacity:g}", "[0, 1]", f"{opacity:g}"
            )
        if not hasattr(shape, "mesh"):
            raise _bad(
                "shape", "expected a handctrl Shape (with .mesh())", "Shape", type(shape).__name__
            )
        vertices, faces = shape.mesh(resolution)
        vertices = as_vectors("vertices", vertices)
        faces = np.asarray(faces)
        if (
            faces.ndim != 2
            or faces.shape[1] != 3
            or not np.issubdtype(faces.dtype, np.integer)
            or faces.min(initial=0) < 0
            or faces.max(initial=0) >= len(vertices)
        ):
            raise _bad(
                "shape", "mesh() returned invalid faces", "(F, 3) vertex indices", f"{faces.shape}"
            )
        self._vis[GROUPS["object"]].set_transform(T)
        self._vis[f"{GROUPS['object']}/mesh"].set_object(
            _mesh(vertices, faces), _material(color, opacity)
        )
        self._object_pose = T
        self._extent["object"] = vertices @ T[:3, :3].T + T[:3, 3]
        self._update_camera()

    def show_contacts(
        self,
        points: Any,
        normals: Any,
        mu: Any,
        forces: Any = None,
        *,
        scale: float | None = None,
        cone_length: float | None = None,
        near: float = 0.1,
        point_radius: float = 0.0025,
        arrow_length: float = 0.03,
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
            Arrow length per newton [m/N]; by default a 1-2-5 value that draws the largest force
            at most ``arrow_length`` long. Shown in the legend.
        cone_length
            Drawn height of the cones [m]; default 1.15 × the longest arrow (2 cm without forces).
        near
            Relative margin below which a cone turns yellow (see :func:`cone_colors`).
        """
        p = as_vectors("points", points)
        n = as_unit_vectors("normals", normals)
        same_shape("points", p, "normals", n)
        m = as_per_contact("mu", mu, p.shape[0])
        f: FloatArray | None = None
        margins: FloatArray | None = None
        relative: FloatArray | None = None
        if forces is not None:
            f = as_vectors("forces", forces)
            same_shape("points", p, "forces", f)
        point_radius = as_scalar("point_radius", point_radius, minimum=0.0, strict=True)
        near = as_scalar("near", near, minimum=0.0)
        k = p.shape[0]
        if f is not None:
            margins, relative, colors = cone_colors(f, n, m, near=near)
            biggest = float(np.max(np.linalg.norm(f, axis=1)))
            if scale is None:
                arrow_length = as_scalar("arrow_length", arrow_length, minimum=0.0, strict=True)
                scale = vg.nice_scale(arrow_length / biggest) if biggest > 0.0 else 0.01
            scale = as_scalar("scale", scale, minimum=0.0, strict=True)
            default_cone = max(1.15 * scale * biggest, 0.01)
        else:
            colors = (vg.GREY,) * k
            default_cone = 0.02
        length = (
            default_cone
            if cone_length is None
            else as_scalar("cone_length", cone_length, minimum=0.0, strict=True)
        )
        for group in ("contacts", "cones", "forces"):
            self._vis[GROUPS[group]].delete()
        draw_contacts(self._vis, p, n, m, colors, length, point_radius)
        extent = [p, p + length * n]
        if f is not None:
            assert scale is not None  # narrowing for mypy: set above whenever forces are given
            draw_arrows(self._vis, p, n, f, colors, scale)
            extent.append(p + scale * f)
            self._legend["forces"] = (
                f"finger forces on the object, drawn from the contact: "
                f"{vg.length_label(scale, 'N')}"
            )
        else:
            self._legend.pop("forces", None)
        self._legend["cones"] = (
            f"friction cones (apex at the contact, half-angle atan μ): "
            f"green inside, yellow within {near:g}·|f| of the boundary, "
            f"red outside"
        )
        self._contacts = {"points": p, "normals": n, "colors": colors, "scale": scale}
        self._extent["contacts"] = np.vstack(extent)
        self._update_camera()
        return ContactsShown(margins, relative, colors, scale, length)

    def show_stiffness(
        self,
        points: Any,
        forces: Any,
        weights: Any = None,
        *,
        kp: Any = None,
        origin: Any = None,
        scale: float | None = None,
        axis_length: float = 0.03,
    ) -> StabilityReport:
        r"""Draw the principal axes of K (eq. 3) at the stiffness centre ρ_s (eq. 66).

        Parameters
        ----------
        points, forces
            Contact points (n, 3) [m] (world frame) and finger forces (n, 3) [N].
        weights
            Relative finger stiffnesses w_i > 0 (scalar or (n,)); they place ρ_s.
        kp
            If given, draw the stabilised stiffness: K of the modified forces
            :math:`f_i + k_{pi}(\rho_i - \rho_s)` with :math:`k_{pi} = k_p w_i` (eqs. 65–68).
        origin
            The object's centre of mass O in the world frame [m]; default: the position of the
            object drawn by :meth:`show_object` (the world origin if none).
        scale
            Drawn half-length per unit eigenvalue [m per N·m/rad]; default a 1-2-5 value that
            makes the largest half-axis at most ``axis_length``.

        Returns
        -------
        The :class:`~handctrl.StabilityReport` of the drawn tensor.
        """
        p = as_vectors("points", points)
        f = as_vectors("forces", forces)
        same_shape("points", p, "forces", f)
        o = self._object_pose[:3, 3] if origin is None else as_vector3("origin", origin)
        rho = p - o
        w = (
            np.ones(p.shape[0])
            if weights is None
            else as_per_contact("weights", weights, p.shape[0], minimum=0.0, strict=True)
        )
        if kp is not None:
            k_p = as_scalar("kp", kp, minimum=0.0, strict=True)
            f = modified_forces(rho, f, k_p * w)
        report = analyze_stability(rho, f)
        assert isinstance(report, StabilityReport)
        center = stiffness_center(rho, w) + o
        lam, U = report.eigenvalues, report.eigenvectors
        biggest = float(np.max(np.abs(lam)))
        if scale is None:
            axis_length = as_scalar("axis_length", axis_length, minimum=0.0, strict=True)
            scale = vg.nice_scale(axis_length / biggest) if biggest > 0.0 else 1.0
        scale = as_scalar("scale", scale, minimum=0.0, strict=True)
        draw_stiffness(self._vis, center, lam, U, scale, report.tol * report.scale)
        which = "stabilised K (finger springs)" if kp is not None else "K"
        self._legend["stiffness"] = (
            f"principal axes of {which} at the stiffness centre: "
            f"{vg.length_label(scale, 'N·m/rad')}; blue λ ≥ 0, "
            f"red λ < 0"
        )
        return report

    def set_status(self, text: str, kind: str = "info") -> None:
        """The status label of the page, e.g. ``("stabilised by k_p = 120 N/m", "stabilized")``.

        ``kind`` is one of :data:`STATUS_KINDS` (it picks the colour).
        """
        if kind not in STATUS_KINDS:
            raise _bad(
                "kind",
                f"expected one of {STATUS_KINDS}, got {kind!r}",
                " | ".join(STATUS_KINDS),
                repr(kind),
            )
        self._status = (str(text), kind)

    def set_visible(self, name: str, visible: bool = True) -> None:
        """Show or hide a group: ``"hand"``, ``"object"``, ``"contacts"``, ``"cones"``,
        ``"forces"``, ``"stiffness"`` or ``"body"`` (all of the grasp)."""
        if name not in GROUPS:
            raise _bad(
                "name",
                f"expected one of {sorted(GROUPS)}, got {name!r}",
                " | ".join(sorted(GROUPS)),
                repr(name),
            )
        self._vis[GROUPS[name]].set_property("visible", bool(visible))

    def set_camera(self, position: Any, target: Any) -> None:
        """Place the camera at ``position`` looking at ``target`` (world frame) [m].

        Without a call the camera frames everything drawn, seen from ``view_direction``.
        """
        pos = as_vector3("position", position)
        tgt = as_vector3("target", target)
        if np.allclose(pos, tgt):
            raise _bad(
                "position",
                "expected a camera position away from the target",
                "position != target",
                "position == target",
            )
        self._camera = (pos, tgt)
        self._update_camera()

    def camera(self) -> tuple[FloatArray, FloatArray]:
        """The current camera (position, target) in the world frame [m]."""
        if self._camera is not None:
            return self._camera
        if not self._extent:
            return np.array([0.5, -0.4, 0.3]), np.zeros(3)
        pts = np.vstack(list(self._extent.values()))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        target = 0.5 * (lo + hi)
        radius = max(float(np.max(np.linalg.norm(pts - target, axis=1))), 0.02)
        distance = radius / np.sin(0.5 * _FOV)
        return target + distance * self._view_direction, target

    def _update_camera(self) -> None:
        point_camera(self._vis, *self.camera())

    # -- convenience -----------------------------------------------------------------------
    def show_grasp(
        self,
        points: Any,
        normals: Any,
        mu: Any,
        forces: Any,
        *,
        shape: Any = None,
        transform_object_to_world: Any = None,
        q: Any = None,
        weights: Any = None,
        kp: Any = None,
        status: str | None = None,
        status_kind: str = "info",
        scale: float | None = None,
    ) -> StabilityReport:
        """Hand (if ``q``), object (if ``shape``), contacts, cones, forces and stiffness axes.

        Everything is in the world frame; the object's centre of mass O (for K and ρ_s) is the
        position of ``transform_object_to_world`` (or of the last drawn object, else the origin).

        The status label is ``status`` if given, otherwise the verdict: "stable", "stabilised
        by k_p = … N/m" (when ``kp`` makes the modified K ⪰ 0) or "unstable". Returns the report
        of the forces as planned (without finger springs).
        """
        if q is not None:
            self.show_hand(q)
        if shape is not None:
            self.show_object(shape, transform_object_to_world)
        shown = self.show_contacts(points, normals, mu, forces, scale=scale)
        rho = as_vectors("points", points) - self._object_pose[:3, 3]
        plain = analyze_stability(rho, as_vectors("forces", forces))
        assert isinstance(plain, StabilityReport)
        drawn = self.show_stiffness(points, forces, weights, kp=kp)
        if status is None:
            if plain.stable:
                status, status_kind = "stable", "stable"
            elif kp is not None and drawn.stable:
                status, status_kind = f"stabilised by k_p = {float(kp):.4g} N/m", "stabilized"
            else:
                status, status_kind = "unstable", "unstable"
        detail = f"least stiffness {drawn.margin:.3g} N·m/rad"
        outside = [i for i, c in enumerate(shown.colors) if c == vg.RED]
        if outside:
            detail += f"; contacts {outside} outside their friction cones"
        self._legend["verdict"] = detail
        self.set_status(status, status_kind)
        return plain

    def animate(
        self,
        times: Any,
        poses: Any,
        forces: Any = None,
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
        t = as_float_array("times", times, ndim=1)
        if t.shape[0] < 2 or np.any(np.diff(t) <= 0.0):
            raise _bad(
                "times",
                "expected at least 2 strictly increasing times",
                "increasing (k,), k >= 2",
                f"shape {t.shape}",
            )
        P = vg.as_transforms("poses", poses)
        if P.shape[0] != t.shape[0]:
            raise _bad(
                "poses",
                f"expected {t.shape[0]} poses (one per time), got {P.shape[0]}",
                f"({t.shape[0]}, 4, 4)",
                f"shape {P.shape}",
            )
        speed = as_scalar("speed", speed, minimum=0.0, strict=True)
        F = None
        if forces is not None:
            if self._contacts is None or self._contacts["scale"] is None:
                raise _bad(
                    "forces",
                    "draw the contacts with forces (show_contacts) before animating them",
                    "show_contacts(..., forces) first",
                    "forces",
                )
            n = self._contacts["points"].shape[0]
            F = as_float_array("forces", forces)
            if F.shape != (t.shape[0], n, 3):
                raise _bad(
                    "forces",
                    f"expected shape ({t.shape[0]}, {n}, 3), got {F.shape}",
                    f"({t.shape[0]}, {n}, 3)",
                    f"{F.shape}",
                )
        nominal_inverse = np.linalg.inv(self._object_pose)
        anim = Animation(default_framerate=1)  # keyframe "frames" are seconds
        for k in range(t.shape[0]):
            D = P[k] @ nominal_inverse  # displacement of the body from its drawn pose
            with anim.at_frame(self._vis, (t[k] - t[0]) / speed) as frame:
                frame[BODY].set_transform(D)
                if F is not None and self._contacts is not None:
                    c = self._contacts  # the arrows live in the body frame: f_body = Dᵀ f
                    draw_arrows(
                        self._vis,
                        c["points"],
                        c["normals"],
                        F[k] @ D[:3, :3],
                        c["colors"],
                        c["scale"],
                        frame=frame,
                    )
        self._vis.set_animation(anim, play=play, repetitions=int(repetitions))
        self._legend["animation"] = f"animation: {t[-1] - t[0]:.3g} s in {t.shape[0]} poses" + (
            f" at {speed:g}× speed" if speed != 1.0 else ""
        )

    # -- export ----------------------------------------------------------------------------
    def scene_paths(self) -> list[str]:
        """The paths of every drawn object, e.g. ``/handctrl/body/cones/0``."""
        return list(self._recorder.paths())

    def html(self) -> str:
        """The self-contained page (meshcat's JavaScript inlined, works offline)."""
        text, kind = self._status
        return render_page(
            self._recorder.commands(),
            title=self.title,
            status=text,
            status_kind=kind,
            legend=tuple(self._legend.values()),
        )

    def save_html(self, path: str | os.PathLike[str]) -> Path:
        """Write :meth:`html` to ``path`` and return the path."""
        out = Path(path)
        out.write_text(self.html(), encoding="utf-8")
        return out
