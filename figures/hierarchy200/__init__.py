"""Supplementary: k = 1..10 strikers on the paper's 200 grains -- one C0 of Eq. (3) for every
soliton, the weakness of the (k+1)-th track, and whether the speeds have settled at 200 grains.

Runs ``hierarchy200.yaml``: group ``strikers`` (k = 1..10 touching strikers at v0 = 1, 200
grains, peaks at every contact).  Derived on (strikers, generation) (NaN where q > k): the speed
table of every primary soliton over the last ``so.FIT_WINDOW`` contacts of its track
(``c0_prime`` ...), ``settle_to_gap`` (|settle of C0'| / C0' gap to the neighbouring level q-1,
q+1), and Eq. (3)'s constant over the same window, ``eq3_c0`` = c / ((P/m)^(1/2) A^((n-1)/2))
with A the mean peak compression, with its relative uncertainties ``eq3_rel_fit``,
``eq3_rel_settle``, ``eq3_rel_amplitude`` (``pipeline.analysis.speed_amplitude``).  Per k:
``extra_track_ratio`` (strength of the (k+1)-th strongest track / the k-th, 0 when none) and
``primary_step_ratio`` (smallest strength(q+1)/strength(q) of the primaries, NaN for k = 1).
Scalar: ``c0_travelling_wave``, C0 of the lattice's exact solitary wave.

The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and ``analyse``), :mod:`.claims`
(``CLAIMS`` and their measures), :mod:`.drawing` (``plot``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "plot"]
