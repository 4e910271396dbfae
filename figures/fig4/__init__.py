"""Two solitons and the secondary soliton of two strikers, Delta x12 = 0 and 0.3.

Runs ``fig4.yaml``: one group swept over ``gap`` (strikers.gaps.0), with peaks and a
compression field.  The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and
``analyse``: the derived dataset), :mod:`.measures` (what the claims measure, with their analysis
choices), :mod:`.claims` (the paper's assertions), :mod:`.drawing` (``plot`` and ``numbers``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import numbers, plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "numbers", "plot"]
