"""Figures in the paper's style (matplotlib, PNG, written atomically).

- :func:`demonstrations_figure`: raw and processed demonstrations (paper Fig. 5).
- :func:`cylinder_figure`: the cylinder with its demonstrations, the generated trajectory and
  the insertion point (Figs. 7 and 23); with an adapted plan, Fig. 25.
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


def cylinder_figure(cylinder, demo_positions: np.ndarray, trajectory: np.ndarray,
                    path: str | Path, insertion: int | None = None,
                    critical: Sequence[int] = (), start=None, target=None,
                    title: str = "GCO: cylinder, demonstrations and generated trajectory",
                    boundary_samples: int = 24, max_rings: int = 60) -> Path:
    """Figs. 7/23/25: the cylinder surface, the demos (thin), the trajectory (thick), the
    insertion point and critical-orientation waypoints."""
    plt = _pyplot()
    fig = plt.figure(figsize=(6.5, 6))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    n = int(cylinder.sections)
    mesh = np.asarray(cylinder.mesh(boundary_samples)).reshape(n, boundary_samples, 3)
    for s in np.unique(np.linspace(0, n - 1, min(n, max_rings)).astype(int)):
        ring = np.vstack([mesh[s], mesh[s][:1]])
        ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color="tab:blue", alpha=0.18, lw=0.6)
    for j in range(0, boundary_samples, max(1, boundary_samples // 8)):
        ax.plot(mesh[:, j, 0], mesh[:, j, 1], mesh[:, j, 2], color="tab:blue", alpha=0.18, lw=0.6)
    for p in demo_positions:
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color="0.35", lw=0.8)
    ax.plot(trajectory[:, 0], trajectory[:, 1], trajectory[:, 2], color="tab:red", lw=2.5,
            label="generated trajectory")
    if len(critical):
        c = trajectory[np.asarray(critical, int)]
        ax.scatter(c[:, 0], c[:, 1], c[:, 2], s=4, color="tab:orange",
                   label=f"{len(critical)} critical orientations")
    if insertion is not None and 0 <= insertion < len(trajectory):
        p = trajectory[insertion]
        ax.scatter([p[0]], [p[1]], [p[2]], s=60, color="k", label="insertion point")
    for label, pt, marker in (("start $p_0$", start, "o"), ("target $p_t$", target, "^")):
        if pt is not None:
            ax.scatter([pt[0]], [pt[1]], [pt[2]], s=50, marker=marker, label=label)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    _equal_axes(ax, np.vstack([mesh.reshape(-1, 3), trajectory]))
    return _save(fig, path)
