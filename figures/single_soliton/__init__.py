"""Supplementary: one soliton's amplitude (Eq. 4), width and kinetic-energy transient.

Runs ``single_soliton.yaml``: group ``one_striker`` (v0 = 1, 100 grains; peaks, the compression
of every contact during [20, 30], the energy series).  Derived (contact j between grain j-1 and
grain j, contact 0 = impact point; lengths in grain diameters, times in time units, energies in
m (2R)^2 / time^2):

- ``amplitude``: mean peak compression over the late speed window, ``speed`` its late-window
  speed; ``amplitude_eq4``: Eq. (4)'s A = ((n+1) m v0^2 / (2P))^(1/(n+1)); ``energy_fraction``:
  the energy of the lattice's solitary wave of the measured amplitude, e_n P A^(n+1)
  (``pipeline.analysis.travelling_wave``), over the striker's 1/2 m v0^2; ``c0_prime``, and the
  C0' that Eq. (6) and the all-energy wave predict;
- ``width`` (compression_time): full width at half maximum of the compression profile along the
  contacts at each sample; ``width_travelling_wave`` (phase): the same estimator on the solitary
  wave of the measured amplitude sampled once per grain at each phase of the grid;
  ``extent``: mean number of contacts whose compression exceeds 1e-3 of the profile's maximum;
- ``ke_swing`` (cycle): peak-to-trough swing of the kinetic energy in each cycle (refined
  extrema), ``ke_swing_time`` and ``ke_swing_contact`` (the soliton's contact at the cycle's
  maximum, along its track), ``ke_swing_steady``: median swing of the second half of the cycles.

The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and ``analyse``), :mod:`.claims`
(``CLAIMS`` and their measures), :mod:`.drawing` (``plot``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "plot"]
