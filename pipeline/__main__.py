"""``python -m pipeline``: the command line (:mod:`pipeline.cli`) as a process."""

import gc
import sys

from pipeline.cli import main

status = main()
# The process ends here.  At exit the interpreter runs the cyclic garbage collector over all
# that is still alive -- every imported module, ~180,000 tracked objects after a run -- only
# to hand the memory back before the OS reclaims it anyway: ~0.3 s of a one-run process
# (benchmarks/bench_startup.py, "interpreter start and exit").  Frozen objects are left out of
# those collections; atexit handlers, the flushing of streams and reference-count cleanup still
# run.  Only here, in the process's own entry: ``main`` itself is called in-process by tests.
gc.freeze()
sys.exit(status)
