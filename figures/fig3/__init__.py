"""Maximum compression (a) and soliton speed (b) at each contact, for solitons kq.

Runs ``fig3.yaml``: group ``strikers`` (k = 1..4 touching strikers on 200 grains, peaks at every
contact).  The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and ``analyse``),
:mod:`.claims` (the transients, and the one-striker C0' against the travelling wave),
:mod:`.drawing` (``plot`` and ``numbers``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import numbers, plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "numbers", "plot"]
