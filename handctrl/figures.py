r"""The paper's figures, recomputed from the library and drawn with matplotlib (no display needed).

Every figure is computed from :func:`handctrl.lsv` of the forces of
:meth:`handctrl.shapes.SuperEllipse.contacts` (eq. 52) or from :mod:`handctrl.decomposition` —
never from the closed forms (54), (56), (59), (30) — so that the tests can hold the drawings
against those closed forms. The data functions return :class:`RegionGrid` arrays; the ``figure*``
functions draw them; :func:`write_figures` writes them all.

=====================  =========================================================================
``fig03_gravity_S``    Fig. 3: areas of S ≥ 0 of the gravity-induced stiffness, Case 4 of §4.1
``fig08_L_concave``    Fig. 8: areas of L > 0 in the (ψ, f_t/f_n) plane, concave m < 1, a = b
``fig09_L_convex``     Fig. 9: the same for 1 < m < 2
``fig10_L_convex``     Fig. 10: the same for m > 2
``fig11_L_ellipse``    Fig. 11: the same for the ellipse m = 2, a > b (eqs. 57–58)
``fig12_astroid``      Fig. 12: L > 0 against S > 0 for the astroid m = 2/3, a = b (spatial)
``fig13_min_gain``     Fig. 13: normalised minimal stabilising gain −L₀/L₁ / (f_n/√(ab)), a = b
=====================  =========================================================================

Figures are built on :class:`matplotlib.figure.Figure` directly (no pyplot, no global backend
switch), so importing this module never opens a window.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import rc_context
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from ._validation import FloatArray, as_float_array, as_scalar
from .decomposition import contact_tensor, gravity_lsv_from_geometry
from .errors import GraspError
from .shapes import SuperEllipse
from .stability import LSV, lsv, modified_forces

__all__ = [
    "FIGURES",
    "RegionGrid",
    "figure3",
    "figure8",
    "figure9",
    "figure10",
    "figure11",
    "figure12",
    "figure13",
    "minimal_gain_surface",
    "placement_lsv",
    "region_L_positive",
    "region_S_positive",
    "region_gravity_S",
    "register_figure",
    "write_figures",
]

FORMATS = ("png", "svg", "pdf")

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")


@dataclass(frozen=True, eq=False)
class RegionGrid:
    r"""A quantity sampled on a grid: ``values[j, i]`` at ``(x[i], y[j])``.

    Attributes
    ----------
    x, y
        Grid axes, (nx,) and (ny,).
    values
        (ny, nx) samples of ``quantity``.
    x_name, y_name, quantity
        Names of the axes and of the sampled quantity (for labels).
    """

    x: FloatArray
    y: FloatArray
    values: FloatArray
    x_name: str
    y_name: str
    quantity: str

    @property
    def positive(self) -> np.ndarray:
        """``values > 0`` (ny, nx): the region drawn shaded."""
        return np.asarray(self.values > 0.0)


def _axis(name: str, value: Any, default: FloatArray) -> FloatArray:
    if value is None:
        return default
    arr = as_float_array(name, value, ndim=1)
    if arr.size < 2 or np.any(np.diff(arr) <= 0.0):
        raise GraspError(
            f"{name}: expected an increasing 1-D grid of at least 2 values",
            argument=name,
            expected="increasing 1-D array",
            received=f"{arr.size}",
        )
    return arr


def _psi_axis(psi: Any, n: int = 181) -> FloatArray:
    grid = _axis("psi", psi, np.linspace(0.0, 0.5 * np.pi, n))
    if grid[0] < 0.0 or grid[-1] > 0.5 * np.pi:
        raise GraspError(
            "psi: expected grasping angles in [0, pi/2]",
            argument="psi",
            expected="0 <= psi <= pi/2",
            received=f"[{grid[0]:g}, {grid[-1]:g}]",
        )
    return grid


def placement_lsv(a: float, b: float, m: float, psi: Any, ratio: Any, fn: float = 1.0) -> LSV:
    r"""L, S, V of the §5 forces :math:`f_i = f_n n_i + f_t\tau_i` (eq. 52) on a (ψ, f_t/f_n) grid.

    Computed by :func:`handctrl.lsv` (batch form) of the placement of
    :meth:`SuperEllipse.contacts`; each of L, S, V has shape (len(ratio), len(psi)).
    """
    shape = SuperEllipse(a, b, m)
    f_n = as_scalar("fn", fn)
    psi = _psi_axis(psi)
    ratio = _axis("ratio", ratio, np.linspace(-3.0, 3.0, 241))
    placements = [shape.contacts(float(p)) for p in psi]
    P = np.stack([c.points for c in placements])  # (nψ, 4, 3)
    N = np.stack([c.normals for c in placements])
    T = np.stack([c.tangents for c in placements])
    forces = f_n * N[None] + (f_n * ratio)[:, None, None, None] * T[None]  # (nr, nψ, 4, 3)
    points = np.broadcast_to(P[None], forces.shape)
    out = lsv(points.reshape(-1, 4, 3), forces.reshape(-1, 4, 3))
    grid = (ratio.size, psi.size)
    return LSV(np.reshape(out.L, grid), np.reshape(out.S, grid), np.reshape(out.V, grid))


def region_L_positive(
    a: float, b: float, m: float, *, psi: Any = None, ratio: Any = None, fn: float = 1.0
) -> RegionGrid:
    r"""L (eq. 10) of the §5 grasp over (ψ, f_t/f_n): the area of L > 0 of Figs. 8–11.

    Parameters
    ----------
    a, b, m
        The superellipse (eq. 47).
    psi
        Grasping angles [rad] in [0, π/2] (default 181 values from 0 to π/2).
    ratio
        Values of f_t/f_n (default 241 values in [−3, 3]).
    fn
        Normal force f_n [N] (its sign matters; its size only scales L).
    """
    psi_ax = _psi_axis(psi)
    ratio_ax = _axis("ratio", ratio, np.linspace(-3.0, 3.0, 241))
    L = placement_lsv(a, b, m, psi_ax, ratio_ax, fn).L
    return RegionGrid(psi_ax, ratio_ax, np.asarray(L), "psi", "ft/fn", "L")


def region_S_positive(
    a: float, b: float, m: float, *, psi: Any = None, ratio: Any = None, fn: float = 1.0
) -> RegionGrid:
    r"""S (eq. 11) of the §5 grasp over (ψ, f_t/f_n): the area of S > 0 of Fig. 12 (eqs. 59–60)."""
    psi_ax = _psi_axis(psi)
    ratio_ax = _axis("ratio", ratio, np.linspace(-3.0, 3.0, 241))
    S = placement_lsv(a, b, m, psi_ax, ratio_ax, fn).S
    return RegionGrid(psi_ax, ratio_ax, np.asarray(S), "psi", "ft/fn", "S")


def minimal_gain_surface(
    a: float, b: float, m: float, *, psi: Any = None, ratio: Any = None, fn: float = 1.0
) -> RegionGrid:
    r"""The normalised minimal stabilising gain of Fig. 13: :math:`(-L_0/L_1)/(f_n/\sqrt{ab})`.

    With equal finger springs k_p the stiffness centre is the geometric centre and
    :math:`L = L_0 + k_p L_1` (§6), so in-plane stability needs :math:`k_p > -L_0/L_1`. L₀ is
    :func:`handctrl.lsv` of the eq. 52 forces; :math:`L_1 = \sum_i |\rho_i - \rho_s|^2` is the L of
    :func:`handctrl.modified_forces` with unit gain and no contact force
    (:math:`4(a^2 c^{4/m} + b^2 s^{4/m})` for this placement). Values ≤ 0 mean the distribution is
    already stable (the figure draws them as 0). For the circle (m = 2, a = b) the value is 1.
    """
    psi_ax = _psi_axis(psi)
    ratio_ax = _axis("ratio", ratio, np.linspace(-1.0, 1.0, 81))
    f_n = as_scalar("fn", fn, minimum=0.0, strict=True)
    L0 = np.asarray(placement_lsv(a, b, m, psi_ax, ratio_ax, f_n).L)
    shape = SuperEllipse(a, b, m)
    L1 = np.empty(psi_ax.size)
    for k, p in enumerate(psi_ax):
        points = shape.contacts(float(p)).points
        L1[k] = lsv(points, modified_forces(points, np.zeros_like(points), 1.0)).L
    values = (-L0 / L1[None, :]) / (f_n / np.sqrt(shape.a * shape.b))
    return RegionGrid(psi_ax, ratio_ax, values, "psi", "ft/fn", "kp_min sqrt(ab)/fn")


def _case4_points(z: float) -> FloatArray:
    """Four planar contacts about the origin with Σ r rᵀ = diag(z, 1, 0), so eq. 31 gives z."""
    u, v = np.sqrt(0.5 * z), np.sqrt(0.5)
    return np.array([[u, 0.0, 0.0], [-u, 0.0, 0.0], [0.0, v, 0.0], [0.0, -v, 0.0]])


def region_gravity_S(z: float, *, phi: Any = None, psi: Any = None) -> RegionGrid:
    r"""S of the gravity-induced stiffness in Case 4 of §4.1 over the (φ, ψ) plane (Fig. 3).

    In the principal axes of J_c, :math:`f_c = f(\sin\varphi, \cos\varphi, 0)` and
    :math:`\rho_c = \rho(\sin\psi, \cos\psi, 0)` (f = ρ = 1 here; the sign of S does not depend on
    them). J_c is :func:`contact_tensor` of four coplanar contacts with
    :math:`\sum r_i r_i^T = \operatorname{diag}(z, 1, 0)`, so that
    :math:`J_c = \operatorname{diag}(1, z, 1+z)` and eq. 31 gives z; S is eq. 26 by
    :func:`gravity_lsv_from_geometry` (eq. 30 is corrupted in the OCR'd paper; see the tests for
    the closed form we verified, :math:`S = f^2\rho^2\sin(\psi-\varphi)(z^2\sin\varphi\cos\psi -
    \cos\varphi\sin\psi)/(1+z)^2`).

    ``values[j, i]`` is S at (φ = phi[i], ψ = psi[j]); defaults: 241 values in [−π, π] each.
    """
    zz = as_scalar("z", z, minimum=0.0, strict=True)
    phi_ax = _axis("phi", phi, np.linspace(-np.pi, np.pi, 241))
    psi_ax = _axis("psi", psi, np.linspace(-np.pi, np.pi, 241))
    J = contact_tensor(_case4_points(zz))
    PH, PS = np.meshgrid(phi_ax, psi_ax)
    f_c = np.stack([np.sin(PH), np.cos(PH), np.zeros_like(PH)], axis=-1)
    rho_c = np.stack([np.sin(PS), np.cos(PS), np.zeros_like(PS)], axis=-1)
    S = gravity_lsv_from_geometry(rho_c, J, f_c).S
    return RegionGrid(phi_ax, psi_ax, np.asarray(S), "phi", "psi", "S")


# -- drawing -----------------------------------------------------------------------------------


def _shade(
    ax: Any, grid: RegionGrid, color: str, *, alpha: float = 0.35, xscale: float = 1.0
) -> None:
    X = grid.x * xscale
    ax.contourf(
        X, grid.y, grid.positive.astype(float), levels=[0.5, 1.5], colors=[color], alpha=alpha
    )
    ax.contour(X, grid.y, grid.values, levels=[0.0], colors=[color], linewidths=1.2)


def _L_figure(
    title: str, cases: Sequence[tuple[str, float, float, float]], mu: float, ratio: FloatArray
) -> Figure:
    fig = Figure(figsize=(6.0, 4.6), layout="constrained")
    ax = fig.add_subplot()
    handles = []
    for k, (label, a, b, m) in enumerate(cases):
        grid = region_L_positive(a, b, m, ratio=ratio)
        color = _COLORS[k % len(_COLORS)]
        _shade(ax, grid, color, xscale=180.0 / np.pi)
        handles.append(Patch(color=color, alpha=0.5, label=f"L > 0, {label}"))
    ax.axhspan(-mu, mu, color="0.5", alpha=0.25, zorder=0)
    handles.append(Patch(color="0.5", alpha=0.4, label=f"friction cone |f_t/f_n| ≤ μ = {mu:g}"))
    ax.set_xlim(0.0, 90.0)
    ax.set_ylim(ratio[0], ratio[-1])
    ax.set_xlabel("grasping angle ψ [deg]")
    ax.set_ylabel("f_t / f_n")
    ax.set_title(title)
    fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize=8)
    return fig


def figure8(ms: Sequence[float] = (0.5, 2.0 / 3.0, 0.9), mu: float = 1.0) -> Figure:
    """Fig. 8: areas of L > 0 for concave superellipses (m < 1, a = b)."""
    cases = [(f"m = {m:.3g}", 1.0, 1.0, m) for m in ms]
    return _L_figure(
        "Fig. 8 — concave shape (m < 1), a = b", cases, mu, np.linspace(-2.0, 2.0, 241)
    )


def figure9(ms: Sequence[float] = (1.2, 1.5), mu: float = 1.0) -> Figure:
    """Fig. 9: areas of L > 0 for convex superellipses with 1 < m < 2 (a = b)."""
    cases = [(f"m = {m:.3g}", 1.0, 1.0, m) for m in ms]
    return _L_figure(
        "Fig. 9 — convex shape (1 < m < 2), a = b", cases, mu, np.linspace(-8.0, 8.0, 241)
    )


def figure10(ms: Sequence[float] = (3.0, 4.0, 8.0), mu: float = 1.0) -> Figure:
    """Fig. 10: areas of L > 0 for convex superellipses with m > 2 (a = b)."""
    cases = [(f"m = {m:.3g}", 1.0, 1.0, m) for m in ms]
    return _L_figure(
        "Fig. 10 — convex shape (m > 2), a = b", cases, mu, np.linspace(-6.0, 6.0, 241)
    )


def figure11(ratios: Sequence[float] = (1.5, 3.0, 10.1), mu: float = 0.2) -> Figure:
    """Fig. 11: areas of L > 0 for ellipses (m = 2) with a/b = z > 1 (eqs. 57–58)."""
    cases = [(f"a/b = {z:.3g}", float(z), 1.0, 2.0) for z in ratios]
    return _L_figure("Fig. 11 — ellipse (m = 2, a > b)", cases, mu, np.linspace(-1.0, 3.0, 241))


def figure12(m: float = 2.0 / 3.0, mu: float = 1.0) -> Figure:
    """Fig. 12: L > 0 against S > 0 for the astroid (m = 2/3, a = b): they never overlap."""
    ratio = np.linspace(-3.0, 3.0, 241)
    psi = np.linspace(0.0, 0.5 * np.pi, 181)
    lsv_grid = placement_lsv(1.0, 1.0, m, psi, ratio)
    fig = Figure(figsize=(6.0, 4.6), layout="constrained")
    ax = fig.add_subplot()
    for k, (name, vals) in enumerate((("L > 0", lsv_grid.L), ("S > 0", lsv_grid.S))):
        grid = RegionGrid(psi, ratio, np.asarray(vals), "psi", "ft/fn", name[0])
        _shade(ax, grid, _COLORS[k], xscale=180.0 / np.pi)
    ax.axhspan(-mu, mu, color="0.5", alpha=0.25, zorder=0)
    fig.legend(
        handles=[
            Patch(color=_COLORS[0], alpha=0.5, label="L > 0"),
            Patch(color=_COLORS[1], alpha=0.5, label="S > 0"),
            Patch(color="0.5", alpha=0.4, label=f"|f_t/f_n| ≤ μ = {mu:g}"),
        ],
        loc="outside lower center",
        ncols=3,
        fontsize=8,
    )
    ax.set_xlim(0.0, 90.0)
    ax.set_ylim(ratio[0], ratio[-1])
    ax.set_xlabel("grasping angle ψ [deg]")
    ax.set_ylabel("f_t / f_n")
    ax.set_title(f"Fig. 12 — astroid (m = {m:.3g}, a = b): L > 0 vs S > 0")
    return fig


def figure13(ms: Sequence[float] = (2.0 / 3.0, 1.5, 2.0, 4.0)) -> Figure:
    """Fig. 13: normalised minimal stabilising gain surfaces over (ψ, f_t/f_n), a = b."""
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3-D projection)

    fig = Figure(figsize=(8.0, 6.5), layout="constrained")
    psi = np.linspace(0.0, 0.5 * np.pi, 46)
    ratio = np.linspace(-1.0, 1.0, 41)
    cols = 2
    rows = int(np.ceil(len(ms) / cols))
    grids = [minimal_gain_surface(1.0, 1.0, m, psi=psi, ratio=ratio) for m in ms]
    top = max(float(np.max(g.values)) for g in grids)
    top = 1.05 * max(top, 1.0)
    norm = Normalize(vmin=0.0, vmax=top)  # one colour scale and z range for every panel
    for k, (m, grid) in enumerate(zip(ms, grids, strict=True)):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        X, Y = np.meshgrid(np.degrees(grid.x), grid.y)
        Z = np.maximum(grid.values, 0.0)
        ax.plot_surface(
            X,
            Y,
            Z,
            cmap="viridis",
            norm=norm,
            linewidth=0,
            antialiased=False,
            rcount=psi.size,
            ccount=ratio.size,
        )
        ax.set_zlim(0.0, top)
        ax.set_xlabel("ψ [deg]", fontsize=8)
        ax.set_ylabel("f_t / f_n", fontsize=8)
        ax.set_zlabel("k_p √(ab) / f_n", fontsize=8)
        ax.set_title(f"m = {m:.3g}", fontsize=9)
        ax.tick_params(labelsize=7)
    fig.suptitle("Fig. 13 — normalised minimal stable gain −L₀/L₁ (a = b)")
    return fig


def figure3(zs: Sequence[float] = (2.0, 10.0)) -> Figure:
    """Fig. 3: areas of S ≥ 0 of the gravity-induced stiffness (Case 4) for z = 2 and z = 10."""
    fig = Figure(figsize=(5.0, 8.0), layout="constrained")
    for k, z in enumerate(zs):
        grid = region_gravity_S(z)
        ax = fig.add_subplot(len(zs), 1, k + 1)
        ax.contourf(
            grid.x, grid.y, (grid.values >= 0.0).astype(float), levels=[0.5, 1.5], colors=["0.6"]
        )
        ax.contour(grid.x, grid.y, grid.values, levels=[0.0], colors=["k"], linewidths=0.8)
        ticks = np.linspace(-np.pi, np.pi, 5)
        labels = ["−π", "−π/2", "0", "π/2", "π"]
        ax.set_xticks(ticks, labels)
        ax.set_yticks(ticks, labels)
        ax.set_xlabel("φ (direction of f_c)")
        ax.set_ylabel("ψ (direction of ρ_c)")
        ax.set_aspect("equal")
        ax.set_title(f"S ≥ 0 (grey), z = {z:g}")
    fig.suptitle("Fig. 3 — areas of positive S (Case 4)")
    return fig


def gain_window(
    a: float = 0.1,
    mu: float = 0.2,
    psi: float = 0.25 * np.pi,
    fn: float = 1.0,
    ft: float = 0.0,
    rotation: float = 0.0,
    disturbances: Any = None,
) -> RegionGrid:
    """The (disturbance, k_p) window of the gain selector for the paper's sphere (§6–7).

    ``values`` holds, per translation radius d (x), the Liapunov lower bound, the certified
    contact-stability upper bound and the paper's (79) and (80), as rows (4, len(d)) [N/m],
    all computed by :func:`handctrl.gain_bounds` (``y`` is the row index).
    """
    from .gains import gain_bounds

    d = np.linspace(1e-3, 0.035, 69) if disturbances is None else np.asarray(disturbances)
    c = SuperEllipse(a, a, 2.0).contacts(psi, fn=fn, ft=ft)
    grasp = c.grasp(mu, f_min=0.0)
    rows = np.empty((4, d.size))
    for j, dj in enumerate(d):
        gb = gain_bounds(grasp, c.forces, disturbance=float(dj), rotation=rotation)
        rows[:, j] = (gb.lower, gb.upper, gb.upper_79, gb.upper_80)
    return RegionGrid(d, np.arange(4.0), rows, "disturbance |Δx| [m]", "bound", "k_p [N/m]")


def figure_gain_window() -> Figure:
    """New (not in the paper): the window between the Liapunov and contact-stability bounds."""
    grid = gain_window()
    d, (lower, upper, b79, b80) = grid.x * 100.0, grid.values
    fig = Figure(figsize=(7.0, 4.6), layout="constrained")
    ax = fig.add_subplot()
    ax.fill_between(
        d,
        lower,
        np.minimum(upper, 60.0),
        where=upper > lower,
        color="tab:green",
        alpha=0.25,
        label="compatible gains (Liapunov and contact stable)",
    )
    ax.plot(d, lower, color="tab:blue", lw=2, label="Liapunov lower bound $f_n/a$ (eq. 65)")
    ax.plot(d, upper, color="tab:red", lw=2, label="contact-stability upper bound (exact)")
    ax.plot(d, b79, "--", color="tab:red", lw=1, label="paper (79), sufficient")
    ax.plot(d, b80, ":", color="tab:red", lw=1, label="paper (80), necessary")
    d_max = 0.1 * 0.2 / np.sqrt(1.0 + 0.2**2) * 100.0
    ax.axvline(d_max, color="k", lw=0.8)
    ax.annotate(
        f"largest disturbance\nwith a compatible gain\n{d_max:.2f} cm",
        (d_max, 22.0),
        xytext=(6, 0),
        textcoords="offset points",
        fontsize=8,
    )
    ax.set(
        xlabel="translational disturbance |Δx| [cm]",
        ylabel="finger stiffness $k_p$ [N/m]",
        ylim=(0.0, 60.0),
        xlim=(d[0], d[-1]),
        title="Sphere a = 10 cm, μ = 0.2, $f_n$ = 1 N, ψ = 45°: the gain window",
    )
    ax.legend(fontsize=8, loc="upper right")
    return fig


#: The figures :func:`write_figures` writes: file stem -> builder returning a Figure.
#: Add a builder here or call :func:`register_figure` — write_figures and ``handctrl figures``
#: pick up every entry.
FIGURES: dict[str, Callable[[], Figure]] = {
    "fig03_gravity_S": figure3,
    "fig08_L_concave": figure8,
    "fig09_L_convex": figure9,
    "fig10_L_convex": figure10,
    "fig11_L_ellipse": figure11,
    "fig12_astroid": figure12,
    "fig13_min_gain": figure13,
    "gain_window": figure_gain_window,
}


def register_figure(name: str, builder: Callable[[], Figure], *, replace: bool = False) -> None:
    """Add a figure to :data:`FIGURES` (file stem ``name``; ``builder()`` returns a Figure)."""
    if not isinstance(name, str) or not name or any(c in name for c in "/\\ "):
        raise GraspError(
            f"name: expected a file stem without separators, got {name!r}",
            argument="name",
            expected="file stem",
            received=repr(name),
        )
    if name in FIGURES and not replace:
        raise GraspError(
            f"name: figure {name!r} is already registered (pass replace=True)",
            argument="name",
            expected="a new name",
            received=repr(name),
        )
    FIGURES[name] = builder


def write_figures(
    outdir: str | Path,
    formats: Iterable[str] = ("png",),
    *,
    names: Iterable[str] | None = None,
    dpi: int = 120,
) -> list[Path]:
    """Draw the figures and write each in every format into ``outdir`` (created if needed).

    Parameters
    ----------
    outdir
        Output directory.
    formats
        Any of ``"png"``, ``"svg"``, ``"pdf"``.
    names
        Which figures (keys of :data:`FIGURES`); default all.
    dpi
        Resolution of the raster formats.

    Returns
    -------
    The written paths, in :data:`FIGURES` order then format order.
    """
    fmts = [formats] if isinstance(formats, str) else list(formats)
    bad = [f for f in fmts if f not in FORMATS]
    if not fmts or bad:
        raise GraspError(
            f"formats: expected a non-empty selection of {FORMATS}, got {fmts}",
            argument="formats",
            expected=str(FORMATS),
            received=str(fmts),
        )
    selected = list(FIGURES) if names is None else list(names)
    unknown = [n for n in selected if n not in FIGURES]
    if unknown:
        raise GraspError(
            f"names: unknown figure(s) {unknown}; known: {list(FIGURES)}",
            argument="names",
            expected=str(list(FIGURES)),
            received=str(unknown),
        )
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    with rc_context({"svg.hashsalt": "handctrl", "svg.fonttype": "path"}):
        for name in selected:
            fig = FIGURES[name]()
            for fmt in fmts:
                path = out / f"{name}.{fmt}"
                metadata = {"Date": None} if fmt in ("svg", "pdf") else None
                fig.savefig(path, format=fmt, dpi=dpi, metadata=metadata)
                written.append(path)
    return written
