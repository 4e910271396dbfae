"""C0'(3/2) of every primary soliton against the number of colliding spheres k.

Runs ``fig2.yaml``: group ``strikers`` (k = 1..10 touching strikers on 300 grains).  Derived on
(strikers, generation), NaN where generation q > k: the speed table of every primary soliton kq
(fitted over the last ``so.FIT_WINDOW`` contacts of its track), ``settle_to_gap`` = |settle| /
(C0' gap to the neighbouring level q-1, q+1 of the same k), and ``grains`` (strikers).  Attrs:
``max_settle_to_gap``, ``settled`` (1 when below ``SETTLE_TO_GAP_LIMIT``), ``hierarchy_ordered``
(1 when C0' falls with generation at every k) and ``c0_prime_travelling_wave`` (one solitary wave
carrying all of one striker's energy).  In the drawing the points of one generation q are joined
across k; the dashed line is that travelling wave.

The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and ``analyse``), :mod:`.claims`
(``CLAIMS`` and their measures), :mod:`.drawing` (``plot`` and ``numbers``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import numbers, plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "numbers", "plot"]
