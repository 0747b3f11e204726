"""Learn a skill: preprocess the bundled demonstrations of one cell and encode the GC.

    python examples/python/01_learn.py [OUT_DIR]
"""
import sys
from pathlib import Path

import numpy as np

import gco
from gco.demos import default_bundle, load_demonstrations

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out")
demos = load_demonstrations(default_bundle())          # {cell: [gco.Demonstration, ...]}
cell = (3, 5)
pre = gco.preprocess(demos[cell], gco.PreprocessOptions())   # RDP, resampling, DTW
cylinder = gco.GeneralizedCylinder.encode(pre.aligned)
areas = np.asarray(cylinder.areas)
print(f"cell {cell}: {len(demos[cell])} demonstrations -> {len(pre.aligned)} x "
      f"{cylinder.sections} aligned poses")
print(f"cylinder: {cylinder.sections} sections, area {areas.min() * 1e4:.1f}-"
      f"{areas.max() * 1e4:.1f} cm^2")
out.mkdir(parents=True, exist_ok=True)
np.save(out / "axis.npy", np.asarray(cylinder.axis))
print(f"wrote {out / 'axis.npy'}")
