"""(a) kinetic energy while one soliton propagates, inset one steady cycle with its
extrema a, b, c; (b) grain velocities at a, b, c.

Runs ``fig6.yaml``: one group, one striker, with the kinetic energy (energy_time), the compression
peaks and a ``velocity`` field (velocity_time, grain) over a short window holding one steady
cycle.  The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and ``analyse``),
:mod:`.claims` (the wavelength, the two grains, the energy exchange), :mod:`.drawing` (``plot``
and ``numbers``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import numbers, plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "numbers", "plot"]
