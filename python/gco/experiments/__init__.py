"""The paper's experiments (Tables 1-3) and the hitl experiment: the harness.

Only :mod:`gco.cli` imports it; the workflow (:mod:`gco.skill`, :mod:`gco.demos`,
:mod:`gco.starts`, :mod:`gco.refine`, :mod:`gco.approval`) never does.

- :mod:`.records`: the one case record and the one result record;
- :mod:`.runner`: the one runner (a per-process context, local processes);
- :mod:`.tables`: phase1, table2, phase2;
- :mod:`.hitl`: obstacle scenes, collisions predicted before execution, refinement.
"""

from .hitl import HITL_SCENES, run_hitl  # noqa: F401
from .records import Case, Result  # noqa: F401
from .runner import Context, Settings, run_cases  # noqa: F401
from .tables import (FAILURE_CLASSES, PAPER, PHASE1_METHODS, PHASE2_METHODS,  # noqa: F401
                     TABLE2_METHODS, format_table, phase1_cases, phase2_cases, run_case,
                     run_experiment, summarize)
