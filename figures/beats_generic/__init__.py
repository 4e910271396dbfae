"""The kinetic-energy lines and beats of three strikers (n = 3/2) and of two
strikers with another force law (n = 2), beside the paper's two strikers at n = 3/2 (Fig. 7).

Runs ``beats_generic.yaml``: groups ``three_strikers`` (case ``three``, solitons 31, 32, 33) and
``other_n`` (case ``n2``, solitons 21, 22 at n = 2), each with the energy series and the
compression peaks.  Per case ``<case>_...`` variables on its own dims ``time_<case>``,
``line_<case>`` (KE lines, 1 = highest frequency, paired with soliton 1 = first generated) and
``pair_<case>`` (the pairwise differences f_i - f_j, i < j, in decreasing order): the KE, its
lines f_i and the soliton speeds c_i in the steady window, lambda_i = c_i / f_i (the paper: 1
grain diameter), the differences of the lines, and the lines of the power envelope |z|^2 of
the band-passed KE (z its analytic signal).  For a sum of tones a_i cos(2 pi f_i t + p_i), |z|^2 =
sum a_i^2 + 2 sum_{i<j} a_i a_j cos(2 pi (f_i - f_j) t + ...) exactly: its lines are the
difference frequencies and nothing else (the envelope |z| itself has their harmonics too).

Units: m = 1, P = 10, grain diameter 2R = 1; frequencies in cycles per time unit, speeds in
grain diameters per time unit.

The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and ``analyse``), :mod:`.claims`
(``CLAIMS`` and their measures), :mod:`.drawing` (``plot`` and ``numbers``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import numbers, plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "numbers", "plot"]
