"""Speed profiles (``pipeline.analysis.speed_profiles``): what a claim reads from a stored speed
against contact -- where it is fastest, where it has slowed half-way, where it has settled --
and where a sweep's deviation has come within a tolerance for good."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.analysis import solitons as so
from pipeline.analysis import speed_profiles as sp

CONTACTS = np.arange(20)


def _overshoot(peak_at: int, final: float = 1.0, top: float = 1.2) -> np.ndarray:
    """A speed that rises linearly to ``top`` at contact ``peak_at`` and decays exponentially
    (length 2 contacts) to ``final``: the shape of a soliton that overshoots its final speed."""
    j = CONTACTS.astype(float)
    rise = final + (top - final) * j / peak_at
    fall = final + (top - final) * np.exp(-(j - peak_at) / 2.0)
    return np.where(j <= peak_at, rise, fall)


def test_reach_interpolates_the_last_crossing() -> None:
    g = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    dev = np.array([0.1, 0.01, 0.002, 0.0005, 0.0001])
    assert sp.reach(g, dev, 1e-3) == pytest.approx(1.0 + 0.5 * (0.002 - 1e-3) / (0.002 - 0.0005))
    assert sp.reach(g, np.full(5, 1e-4), 1e-3) == 0.0  # within from the first point on
    assert math.isnan(sp.reach(g, np.full(5, 0.1), 1e-3))  # never within
    assert math.isnan(sp.reach(g, np.array([1e-4, 1e-4, 0.1, 1e-4, 0.1]), 1e-3))  # leaves it again at the end


def test_fastest_and_halfway_contacts_of_an_overshoot() -> None:
    c = _overshoot(6)
    assert sp.fastest_contact(CONTACTS, c, last_contact=19) == 6
    # half-way from 1.2 to 1.0 (1.1) is passed where exp(-(j - 6) / 2) <= 1/2: j >= 6 + 2 ln 2 = 7.39
    assert sp.halfway_contact(CONTACTS, c, 1.0, last_contact=19) == 8
    assert sp.fastest_contact(CONTACTS, c, last_contact=3) == 3  # only the rise is inside the window
    assert sp.halfway_contact(CONTACTS, c, 1.0, last_contact=3) is None  # it never slows there
    assert sp.fastest_contact(CONTACTS, np.full(20, np.nan), 19) is None  # no track


def test_settled_contacts_follow_the_tolerance_over_a_sweep() -> None:
    """The settled contact of each profile is where |c/c_final - 1| stays below the tolerance:
    exp(-(j - 6) / 2) * 0.2 <= tol, i.e. j >= 6 + 2 ln(0.2 / tol); a tighter tolerance settles
    later, and every profile gives what the single-profile function gives."""
    speed = np.stack([_overshoot(6), _overshoot(4)])[:, np.newaxis, :]  # (run, soliton, contact)
    final = np.ones((2, 1))
    last = np.full((2, 1), 19)
    loose, tight = (sp.settled_contacts(CONTACTS, speed, final, last, t) for t in (1e-2, 1e-3))
    assert loose.shape == (2, 1)
    assert loose[0, 0] == math.ceil(6 + 2 * math.log(0.2 / 1e-2))
    assert np.all(tight > loose)
    for i in range(2):
        assert tight[i, 0] == so.settled_contact_of(CONTACTS, speed[i, 0], 1.0, 1e-3, 19)
    never = sp.settled_contacts(CONTACTS, speed, final, np.full((2, 1), 19), 1e-9)
    assert np.all(never == -1)  # not settled before the end of the fit window
