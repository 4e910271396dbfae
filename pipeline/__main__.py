"""``python -m pipeline``: the command line (:mod:`pipeline.cli`) as a process.

The guard keeps a worker process that is spawned rather than forked (where the platform has no
fork) from running the command again when it imports this module."""

import gc
import sys

if __name__ == "__main__":
    from pipeline.workflow import process

    process.collect_less()

    from pipeline.cli import main

    status = main()
    # the process ends here: its final collections skip what it holds (workflow.process);
    # atexit handlers, the flushing of streams and reference-count cleanup still run.  Only
    # here, in the process's own entry: ``main`` is called in-process by tests.
    gc.freeze()
    sys.exit(status)
