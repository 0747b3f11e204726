"""Where the bundled files are: from the installed package, else the source tree, never the
current directory (a quick start works from anywhere)."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def data_path(name: str) -> Path:
    """A bundled demonstration set (``demos``, ``demos_ideal``, ``demos_2x4``) or asset
    (``scenes``, ``urdf``, ``scenes/ceiling_t24.toml``, ...): the installed package's copy, else
    the source tree's. ValueError naming what exists when there is no such file."""
    rel = Path(name)
    if rel.is_absolute() or ".." in rel.parts or not rel.parts:
        raise ValueError(f"data_path: {name!r} is not the name of a bundled file")
    for root in (_PACKAGE, _PACKAGE.parents[1]):
        for kind in ("data", "assets"):
            p = root / kind / rel
            if p.exists():
                return p
    known = sorted({p.name for root in (_PACKAGE, _PACKAGE.parents[1]) for kind in ("data", "assets")
                    if (root / kind).is_dir() for p in (root / kind).iterdir()})
    raise ValueError(f"data_path: no bundled {name!r} (bundled: {', '.join(known)})")
