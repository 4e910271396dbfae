"""Beats of the kinetic energy when two solitons propagate, initial gap Delta x12 = 0, 0.1,
0.2, 0.3 (rows a-d).  Left: KE against time with the Hilbert envelope of its oscillation in the
steady window; right: the KE spectrum there, with the two lines and the speeds c1, c2 of the
solitons (expected at f = c / lambda, lambda = 1 grain diameter).

Runs ``fig7.yaml``: one group, two strikers, the gap swept (dim ``member``, coordinate ``gap``),
with the kinetic energy and the compression peaks.  Derived on ``member`` (first) and ``time``,
``frequency`` (a common grid), ``line`` (1 = higher frequency) or ``soliton`` (1 = first
generated): the KE with its envelope, its spectrum, the two lines f1 > f2, the speeds c1 > c2,
the beat frequency from the envelope, and the comparisons f_i vs c_i / lambda and beat vs
f1 - f2 vs (c1 - c2) / lambda.

Units: m = 1, P = 10, grain diameter 2R = 1; time in the resulting unit; frequencies in cycles per
time unit.

The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and ``analyse``), :mod:`.claims`
(``CLAIMS`` and their measures), :mod:`.drawing` (``plot`` and ``numbers``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import numbers, plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "numbers", "plot"]
