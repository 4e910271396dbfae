"""How a process of the pipeline treats Python's cyclic garbage collector.

A command is a short process that mostly allocates what it keeps until it exits: the modules it
imports (xarray, pandas, numba, matplotlib: ~180,000 tracked objects), the kernels numba loads,
the figures' modules and scenarios.  Python's defaults (a collection of the youngest objects every
700 allocations, of the middle generation every 10 of those) walk them again and again while they
are being made: for one ``simulate`` of the reference scene ~0.15 s of collections (~0.07 s with
:func:`collect_less`), for a figure worker 0.35-0.55 s (measured:
benchmarks/bench_startup.py prints the collector's time).  What is freed in cycles (a closed
matplotlib figure) is still collected, a little later.

:func:`collect_less` is called by the process's entry (``python -m pipeline``) and by each
figure worker.  Where a process forks or is about to exit it calls ``gc.freeze``: every object
alive then is left out of all later collections -- before a fork, so the children's collections
never walk, nor write to (and so copy), the pages they inherit (Python's advice for a process
that forks); before the exit, so the interpreter's final collections skip what it imported
(~0.3 s of a one-run process).
"""

import gc

YOUNG_THRESHOLD = 10_000
"""Allocations between collections of the youngest objects (Python's default: 700).  With it,
~30 young and no full collections per figure worker for figures 1-7 instead of ~500 and 4."""
MIDDLE_THRESHOLD = 100
"""Young collections between collections of the middle generation (Python's default: 10): what
survived a young collection is mostly kept to the end, and walking it again cost a one-run
``simulate`` 3 middle collections, 0.07-0.10 s (none with this; the young ones 0.05-0.08 s either
way; measured with ``gc.callbacks``).  The oldest generation keeps its threshold."""


def collect_less() -> None:
    """Collect the youngest objects every :data:`YOUNG_THRESHOLD` allocations and the middle
    generation every :data:`MIDDLE_THRESHOLD` young collections."""
    gc.set_threshold(YOUNG_THRESHOLD, MIDDLE_THRESHOLD, gc.get_threshold()[2])
