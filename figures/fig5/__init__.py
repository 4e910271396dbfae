"""C0' of the two solitons of two strikers against the initial gap Delta x12.

Runs ``fig5.yaml``: group ``gap`` (two strikers, gap swept) and ``single`` (one striker, the
one-ball value).  The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and
``analyse``), :mod:`.claims` (the speeds against the one-ball value, the settling),
:mod:`.drawing` (``plot`` and ``numbers``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import numbers, plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "numbers", "plot"]
