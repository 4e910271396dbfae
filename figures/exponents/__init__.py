"""The power laws of the solitary-wave speed (paper Eq. 5 and 7).

    c = C0'(n) (P/m)^(1/(n+1)) v0^((n-1)/(n+1))          (Hertz n = 3/2: Eq. 7)

Runs ``exponents.yaml``: v0 sweeps for n = 3/2 (``velocity``) and n = 2, 5/2, 3
(``velocity_other_n``), a force-constant sweep (``stiffness``) and a mass sweep (``mass``) at
n = 3/2, v0 = 1, and the n = 3/2 v0 sweep with the paper's method (``paper_setting``: gear4 at
dt = 1e-4); the ``*_halved`` groups rerun some members at half the step, for the speed error of
the step.  The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and ``analyse``:
the speeds and the fitted laws), :mod:`.claims` (the exponents against the paper's laws),
:mod:`.drawing` (``plot`` and ``numbers``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import numbers, plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "numbers", "plot"]
