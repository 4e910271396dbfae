"""Replication pipeline for "Multisoliton propagation in a linear granular chain"
(Phys. Rev. E 67, 066607, 2003).  See README.md for the conventions.

numba's on-disk cache checks only the source file of the function it compiled, not the files
of the kernels it calls, so an edited step function could be served stale from a cached loop.
The cache therefore lives in a folder named after a hash of every kernel source, set here
before numba is imported (unless the user set NUMBA_CACHE_DIR).
"""

import hashlib
import os
from pathlib import Path

__version__ = "0.1.0"


def _kernel_cache_dir() -> Path:
    kernels = Path(__file__).parent / "engine" / "kernels"
    h = hashlib.sha256()
    for f in sorted(kernels.glob("*.py")):
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    return Path(__file__).resolve().parent.parent / ".cache" / "numba" / h.hexdigest()[:16]


os.environ.setdefault("NUMBA_CACHE_DIR", str(_kernel_cache_dir()))
