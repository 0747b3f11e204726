"""Execute an approved plan file in PyBullet and print the outcome (Table 1's classes).

    python examples/python/04_execute.py [OUT_DIR]
"""
import sys
from pathlib import Path

from gco.approval import approve_and_execute
from gco.planfile import load_plan
from gco.worksite import load_worksite

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out")
rec = load_plan(out / "plan.json")
ws = load_worksite(rec.scene)
res = approve_and_execute(rec.joints, ws, rec.cell, approve=lambda: rec.approved)
if not res.approved:
    print("not approved: nothing executed")
    sys.exit(1)
o = res.outcome
print(f"outcome: {o.status}, volumetric difference {o.volumetric_difference * 1e6:.2f} cm^3 "
      f"(threshold {o.threshold * 1e6:.1f} cm^3)")
sys.exit(0 if o.success else 1)
