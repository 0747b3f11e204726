"""Approve: preview a plan (rendered strip + cylinder plot) and decide before any execution.

    python examples/python/03_approve.py [OUT_DIR] [--yes]

Without --yes the terminal asks y/n (default no). The decision is stored in the plan file
with the plan's content hash and the time: a plan changed afterwards is no longer approved.
"""
import sys
from pathlib import Path

from gco.approval import ask_terminal, preview
from gco.planfile import approve, load_plan, save_plan
from gco.worksite import load_worksite

args = [a for a in sys.argv[1:] if not a.startswith("--")]
out = Path(args[0] if args else "examples_out")
rec = load_plan(out / "plan.json")
ws = load_worksite(rec.scene)
info = preview(rec, ws, out)                           # headless: TinyRenderer
print(f"preview: {', '.join(info['files'].values())} (simulated outcome: {info['simulated']})")
approved = rec.status == "Ok" and ("--yes" in sys.argv or ask_terminal())
if rec.status == "Ok":
    approve(rec, "approved" if approved else "rejected")
save_plan(out / "plan.json", rec)
print(f"approved: {'yes' if approved else 'no'}")
sys.exit(0 if approved else 1)
