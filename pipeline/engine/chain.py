"""The physics in plain Python: bodies, contacts, initial state, natural units, energies.

Bodies are stored strikers first: body 0 is the last striker (striker k), body k-1 is
striker 1 (the one touching the chain), body k is chain grain 0.  The physics indices of
``pipeline.scenes.model`` map to them as

    grain g    <->  body g + k            (strikers are grains -1 .. -k)
    contact j  <->  internal contact j + k - 1, between body j+k-1 and body j+k

so contact 0 (the impact point) is internal contact k-1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.scenes.model import Law, NaturalScales, Scene, natural_scales
from pipeline.scenes.model import fastest_angular_frequency as fastest_angular_frequency


@dataclass(frozen=True)
class Bodies:
    """Arrays the kernels work on (see module docstring for the order)."""

    strikers: int
    grains: int
    mass: np.ndarray  # (M,)
    gap: np.ndarray  # (M-1,) initial free distance at each internal contact, grain diameters
    P: np.ndarray  # (M-1,) force constant of each contact
    n: float
    v_init: np.ndarray  # (M,) initial velocities

    @property
    def size(self) -> int:
        return self.mass.shape[0]

    def body(self, grain: int) -> int:
        """Body index of physics grain ``grain`` (negative for strikers)."""
        return grain + self.strikers

    def internal(self, contact: int) -> int:
        """Internal contact index of physics contact ``contact`` (0 = impact point)."""
        return contact + self.strikers - 1

    def grain_of_body(self, body: np.ndarray | int) -> np.ndarray | int:
        return body - self.strikers

    def contact_of_internal(self, b: np.ndarray | int) -> np.ndarray | int:
        return b - self.strikers + 1


def build_bodies(scene: Scene) -> Bodies:
    """Bodies of a scene: k strikers (with the scene's gaps) then N grains at rest, touching."""
    k, N = scene.strikers.count, scene.chain.grains
    # striker s (1 = the first to hit) is body k - s
    mass = np.concatenate([np.array(scene.strikers.masses()[::-1], float), np.full(N, scene.chain.mass)])
    gap = np.zeros(k + N - 1)
    for s, g in enumerate(scene.strikers.gap_list(), start=1):
        # gap between striker s and striker s+1 sits at internal contact k - s - 1
        gap[k - s - 1] = g
    v = np.zeros(k + N)
    v[:k] = scene.strikers.velocities()[::-1]
    return Bodies(k, N, mass, gap, np.full(k + N - 1, scene.law.P), scene.law.n, v)


def scales_of(scene: Scene) -> NaturalScales:
    return natural_scales(scene.law, scene.strikers.m0, scene.strikers.v0)


def initial_state(bodies: Bodies) -> np.ndarray:
    """State (5, M): displacement 0, the initial velocities, acceleration 0 (nothing overlaps
    at t = 0), higher derivatives 0."""
    y = np.zeros((5, bodies.size))
    y[1] = bodies.v_init
    return y


def _column(a: np.ndarray, like: np.ndarray) -> np.ndarray:
    """Per-body (or per-contact) constants shaped to broadcast over the trailing axes of ``like``."""
    return a.reshape(a.shape + (1,) * (like.ndim - 1))


def overlaps(u: np.ndarray, bodies: Bodies) -> np.ndarray:
    """Compression of every internal contact (negative: apart); ``u`` is (M,) or (M, K)."""
    return u[:-1] - u[1:] - _column(bodies.gap, u)


# the sums below are np.sum's own reduction, called without np.sum's argument handling (a few
# us a call: a small sweep member's run calls them at its start and end)


def kinetic_energy(v: np.ndarray, bodies: Bodies) -> float | np.ndarray:
    """1/2 sum m v^2 over the bodies; per column for ``v`` of shape (M, K)."""
    return 0.5 * np.add.reduce(_column(bodies.mass, v) * v * v, axis=0)


def potential_energy(u: np.ndarray, bodies: Bodies) -> float | np.ndarray:
    """sum P d_+^(n+1) / (n+1) over the contacts; per column for ``u`` of shape (M, K)."""
    d = np.maximum(overlaps(u, bodies), 0.0)
    return np.add.reduce(_column(bodies.P, u) * d ** (bodies.n + 1.0), axis=0) / (bodies.n + 1.0)


def momentum(v: np.ndarray, bodies: Bodies) -> float:
    """sum m v over the bodies."""
    return float(np.add.reduce(bodies.mass * v, axis=None))


def total_energy(y: np.ndarray, bodies: Bodies) -> float | np.ndarray:
    """Kinetic plus potential energy of a state whose rows 0 and 1 are displacements and
    velocities (each (M,) or (M, K))."""
    return kinetic_energy(y[1], bodies) + potential_energy(y[0], bodies)


def relative_drift(energy: np.ndarray) -> float:
    """max |E(t) - E(0)| / |E(0)| of an energy series (NaN padding dropped; NaN if empty)."""
    e = np.asarray(energy, float)
    e = e[np.isfinite(e)]
    return float(np.max(np.abs(e - e[0])) / abs(e[0])) if e.size else float("nan")


def c0_prime(speed: float, law: Law, grain_mass: float, v0: float) -> float:
    """C0'(n) of Eq. (5): c / ((P/m)^(1/(n+1)) v0^((n-1)/(n+1)))."""
    n = law.n
    return speed / ((law.P / grain_mass) ** (1.0 / (n + 1.0)) * v0 ** ((n - 1.0) / (n + 1.0)))
