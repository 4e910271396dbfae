"""Supplementary: two strikers -- the secondary soliton needs touching, the gapped solitons'
initial separation, unequal striker velocities.

Runs ``two_strikers.yaml``: group ``gaps`` (Delta x12 = 0, 0.3, 3.0) and the unequal-velocity
groups ``faster_first`` (v01, v02 = 1.0, 0.7) and ``faster_second`` (0.7, 1.0).  Derived, per gap
(contact j between grain j-1 and grain j, contact 0 = impact point; lengths in grain diameters,
times in time units): ``arrival_time`` and ``peak_amplitude`` of the tracks (gap, track, contact),
track 1 and 2 the primaries in generation order and track 3 the strongest other track (the
secondary soliton where there is one); ``third_track_ratio`` (strength of track 3 / strength of
track 2, 0 when there is no third track); ``separation`` (gap, contact): the distance from soliton
2, when its maximum arrives at contact j, ahead to soliton 1 (contact of soliton 1 at that time,
interpolated along its track, minus j).  Per order of the unequal strikers: the two primaries'
late-window ``unequal_speed`` and its uncertainty, ``unequal_amplitude`` (mean peak compression
over the same window) and the strikers' ``unequal_velocity``.

The figure's files, one job each: :mod:`.analysis` (``VARIABLES`` and ``analyse``), :mod:`.claims`
(``CLAIMS`` and their measures), :mod:`.drawing` (``plot``).
"""

from .analysis import VARIABLES, analyse
from .claims import CLAIMS
from .drawing import plot

__all__ = ["CLAIMS", "VARIABLES", "analyse", "plot"]
