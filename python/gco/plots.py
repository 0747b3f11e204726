"""Figures in the paper's style (matplotlib, PNG, written atomically).

- :func:`demonstrations_figure`: raw and processed demonstrations (paper Fig. 5).
- :func:`cylinder_figure`: the cylinder with its demonstrations, the generated trajectory and
  the insertion point (Figs. 7 and 23); with an adapted plan, Fig. 25; with the cell's grid
  opening and seated tile and a site's words, the plan preview's.
- :func:`grid_map_figure`: the grid from above, cells numbered, the target and the robot.
- :func:`strip_figure`: rendered frames with captions (the preview's strip).
Execution strips (Figs. 24 and 26) are rendered by :func:`gco.sim.render_execution`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .atomic import replacing


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: str | Path) -> Path:
    try:
        with replacing(path, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=110, bbox_inches="tight")
    finally:
        _pyplot().close(fig)
    return Path(path)


def _equal_axes(ax, points: np.ndarray) -> None:
    lo, hi = points.min(axis=0), points.max(axis=0)
    mid, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 1e-3)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))  # equal limits draw to scale only in a cubic box
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")


def demonstrations_figure(raw: Sequence, aligned_positions: np.ndarray, path: str | Path) -> Path:
    """Fig. 5: (a) the raw demonstrations, (b) resampled and aligned (m, n, 3)."""
    plt = _pyplot()
    fig = plt.figure(figsize=(10, 4.5))
    pts = np.concatenate([np.asarray(d.positions) for d in raw] + [aligned_positions.reshape(-1, 3)])
    for k, (title, tracks) in enumerate(
            [(f"(a) raw: {', '.join(str(len(d)) for d in raw)} samples",
              [np.asarray(d.positions) for d in raw]),
             (f"(b) processed: {aligned_positions.shape[0]} x {aligned_positions.shape[1]} aligned",
              list(aligned_positions))]):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        for i, p in enumerate(tracks):
            ax.plot(p[:, 0], p[:, 1], p[:, 2], lw=1, label=f"demo {i + 1}")
        ax.set_title(title, fontsize=9)
        _equal_axes(ax, pts)
    fig.axes[0].legend(fontsize=7, loc="upper left")
    return _save(fig, path)


#: the cylinder figure's legend in the paper's words, and in a site supervisor's
PAPER_WORDS = dict(cylinder="cylinder", demos="demonstrations", trajectory="generated trajectory",
                   critical="critical orientations", insertion="insertion point",
                   start="start $p_0$", target="target $p_t$")
SITE_WORDS = dict(cylinder="space the demonstrations used", demos="demonstrations (taught)",
                  trajectory="planned tile path", critical="orientation held",
                  insertion="narrowest point (tile passes the grid)", start="start",
                  target="tile seated")


def _rectangle(ax, centre, half, z, **kw) -> None:
    """An axis-aligned rectangle outline at height z (3-D axes)."""
    (cx, cy), (hx, hy) = centre, half
    xs = [cx - hx, cx + hx, cx + hx, cx - hx, cx - hx]
    ys = [cy - hy, cy - hy, cy + hy, cy + hy, cy - hy]
    ax.plot(xs, ys, [z] * 5, **kw)


def cylinder_figure(cylinder, demo_positions: np.ndarray, trajectory: np.ndarray,
                    path: str | Path, insertion: int | None = None,
                    critical: Sequence[int] = (), start=None, target=None,
                    title: str = "GCO: cylinder, demonstrations and generated trajectory",
                    boundary_samples: int = 24, max_rings: int = 60, worksite=None, cell=None,
                    words: dict = PAPER_WORDS, max_marks: int = 40) -> Path:
    """Figs. 7/23/25: the cylinder surface, the demos (thin), the trajectory (thick, drawn
    last so that nothing hides it), the insertion point and the critical-orientation waypoints
    (at most `max_marks` of them, evenly spread: the legend gives the count). With `worksite`
    and `cell` also the cell's grid opening (green) and the tile at its seat. Equal axes, the
    box to scale. `words`: PAPER_WORDS or SITE_WORDS."""
    plt = _pyplot()
    fig = plt.figure(figsize=(7.5, 7))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    n = int(cylinder.sections)
    mesh = np.asarray(cylinder.mesh(boundary_samples)).reshape(n, boundary_samples, 3)
    for k, s in enumerate(np.unique(np.linspace(0, n - 1, min(n, max_rings)).astype(int))):
        ring = np.vstack([mesh[s], mesh[s][:1]])
        ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color="tab:blue", alpha=0.15, lw=0.6,
                label=words["cylinder"] if k == 0 else None)
    for j in range(0, boundary_samples, max(1, boundary_samples // 8)):
        ax.plot(mesh[:, j, 0], mesh[:, j, 1], mesh[:, j, 2], color="tab:blue", alpha=0.15, lw=0.6)
    for k, p in enumerate(demo_positions):
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color="0.45", lw=0.7,
                label=words["demos"] if k == 0 else None)
    extra = []
    if worksite is not None and cell is not None:
        c = worksite.cell_center(*cell)
        _rectangle(ax, c[:2], worksite.opening / 2, worksite.plane_height, color="tab:green",
                   lw=2.2, label=f"grid opening of cell {cell[0]},{cell[1]}")
        _rectangle(ax, c[:2], worksite.module / 2 + worksite.tee_width / 2,
                   worksite.plane_height, color="0.3", lw=1.0)
        seat, _ = worksite.cell_target(*cell)
        _rectangle(ax, seat[:2], np.asarray(worksite.tile_size[:2]) / 2, seat[2], color="goldenrod",
                   lw=2.0, ls="--", label="tile at its seat")
        h = worksite.module / 2 + worksite.tee_width
        extra = [np.array([c[0] - h[0], c[1] - h[1], c[2]]), np.array([c[0] + h[0], c[1] + h[1], c[2]])]
    if len(critical):
        crit = np.asarray(critical, int)
        shown = crit[np.unique(np.linspace(0, len(crit) - 1, min(len(crit), max_marks)).astype(int))]
        c = trajectory[shown]
        ax.scatter(c[:, 0], c[:, 1], c[:, 2], s=10, color="tab:orange", alpha=0.7, depthshade=False,
                   label=f"{words['critical']} ({len(shown)} of {len(crit)} shown)")
    ax.plot(trajectory[:, 0], trajectory[:, 1], trajectory[:, 2], color="tab:red", lw=2.8,
            label=words["trajectory"], zorder=10)
    if insertion is not None and 0 <= insertion < len(trajectory):
        p = trajectory[insertion]
        ax.scatter([p[0]], [p[1]], [p[2]], s=60, color="k", label=words["insertion"], zorder=11)
    for key, pt, marker in (("start", start, "o"), ("target", target, "^")):
        if pt is not None:
            ax.scatter([pt[0]], [pt[1]], [pt[2]], s=50, marker=marker, label=words[key], zorder=11)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    _equal_axes(ax, np.vstack([mesh.reshape(-1, 3), trajectory] + extra))
    return _save(fig, path)


def grid_map_figure(worksite, cell, path: str | Path, tool_xy: np.ndarray | None = None,
                    title: str | None = None) -> Path:
    """A top-down map of the grid for a person on site: every cell numbered "row,col", the
    target cell green, the robot's base and platform, the obstacles' footprints (named) and,
    if given, the planned path of the tool seen from above."""
    from matplotlib.patches import Rectangle

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    mx, my = (float(v) for v in worksite.module)
    ox, oy = (float(v) for v in worksite.origin)
    for r in range(worksite.rows):
        for c in range(worksite.cols):
            target = (r, c) == tuple(cell)
            ax.add_patch(Rectangle((ox + c * mx, oy + r * my), mx, my, fill=True,
                                   fc="tab:green" if target else "0.96", ec="0.45", lw=1.0))
            ax.text(ox + (c + 0.5) * mx, oy + (r + 0.5) * my, f"{r},{c}", ha="center",
                    va="center", fontsize=9, color="white" if target else "0.25",
                    weight="bold" if target else None)
    for name, size, p in worksite.obstacles:
        ax.add_patch(Rectangle((p[0] - size[0] / 2, p[1] - size[1] / 2), size[0], size[1],
                               fc="tab:blue", alpha=0.35, ec="tab:blue", hatch="//"))
        ax.text(p[0], p[1], name.replace("_", " "), ha="center", va="center", fontsize=8,
                color="navy", rotation=90 if size[1] > size[0] else 0,
                bbox=dict(fc="white", ec="none", alpha=0.8, pad=1.5))
    bp = worksite.base_pose
    if worksite.platform_size is not None:
        ps = worksite.platform_size
        ax.add_patch(Rectangle((bp[0] - ps[0] / 2, bp[1] - ps[1] / 2), ps[0], ps[1],
                               fc="0.55", alpha=0.4, ec="0.3", label="platform"))
    ax.plot([bp[0]], [bp[1]], "o", ms=14, color="0.3", label="robot base")
    if tool_xy is not None and len(tool_xy):
        ax.plot(tool_xy[:, 0], tool_xy[:, 1], color="tab:red", lw=1.8, label="planned tool path")
        ax.plot([tool_xy[0, 0]], [tool_xy[0, 1]], "o", color="tab:red", ms=6)
    ax.set_aspect("equal")
    lo, hi = worksite.extent
    pts = np.array([lo, hi, bp[:2]])
    ax.set_xlim(pts[:, 0].min() - 0.4, pts[:, 0].max() + 0.4)
    ax.set_ylim(pts[:, 1].min() - 0.4, pts[:, 1].max() + 0.4)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or f"Grid seen from above, cells row,col: target cell {cell[0]},{cell[1]} "
                 "(green)",
                 fontsize=11)
    ax.legend(fontsize=8, loc="upper right")
    return _save(fig, path)


def strip_figure(frames: Sequence[np.ndarray], captions: Sequence[str], path: str | Path,
                 title: str = "", columns: int = 3) -> Path:
    """Rendered frames in rows of `columns`, each captioned (its time and phase)."""
    plt = _pyplot()
    rows = -(-len(frames) // columns)
    h, w = frames[0].shape[:2]
    fig, axes = plt.subplots(rows, columns, figsize=(columns * w / 110, rows * (h + 40) / 110),
                             squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, frame, text in zip(axes.flat, frames, captions):
        ax.imshow(frame)
        ax.set_title(text, fontsize=11)
    if title:
        fig.suptitle(title, fontsize=12)
    fig.tight_layout()
    return _save(fig, path)
