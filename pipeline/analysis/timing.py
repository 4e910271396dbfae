"""Wall-clock timing of scenes: fresh runs in interleaved passes after a warm-up, and the check
that the timed reruns reproduce the stored runs bit for bit.

Times in seconds (each run's own ``wall_time_s``, the integration only); arrays are indexed
(pass, scene).  Used by a figure's timing stage (``pipeline.workflow.timing``), never by an
analysis: the timings are measurements, stored as raw data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from pipeline.engine.simulate import simulate
from pipeline.scenes.model import Scene
from pipeline.store import members


@dataclass(frozen=True)
class Timed:
    """Wall times of fresh runs: ``walls`` (passes, scenes) in seconds, and the datasets of the
    last pass (one per scene)."""

    walls: np.ndarray
    last: list[xr.Dataset]

    @property
    def median(self) -> np.ndarray:
        """Median wall time of each scene over the passes (s)."""
        return np.median(self.walls, axis=0)


def timed_scene(scene: Scene) -> Scene:
    """``scene`` without its energy series: what a figure's run pays for (the diagnostics of a
    study do not change the trajectory, so the final state still compares bit for bit)."""
    return scene.model_copy(update={"record": scene.record.model_copy(update={"energy": None})})


def time_scenes(scenes: list[Scene], repeats: int) -> Timed:
    """Fresh runs of ``scenes``: one untimed warm-up run per integrator (it loads the compiled
    kernels), then ``repeats`` interleaved passes over all scenes, each timed by the run's own
    ``wall_time_s``."""
    for first in {sc.method.integrator: sc for sc in reversed(scenes)}.values():
        simulate(first)
    walls = np.full((repeats, len(scenes)), np.nan)
    last: list[xr.Dataset] = []
    for r in range(repeats):
        last = []
        for i, sc in enumerate(scenes):
            ds = simulate(sc)
            walls[r, i] = float(ds.attrs["wall_time_s"])
            last.append(ds)
    return Timed(walls, last)


def member_scenes(ds: xr.Dataset) -> list[Scene]:
    """The scene of every member of a group's raw dataset (``pipeline.store.members``)."""
    return [Scene.model_validate(s) for s in members.scenes(ds)]


def reproduce(reruns: list[xr.Dataset], raw: xr.Dataset) -> bool:
    """Whether every rerun (member ``i`` of the sweep dataset ``raw``) ends in the raw run's final
    velocities bit for bit (the raw's grain axis may be padded past the rerun's grains)."""
    return all(
        np.array_equal(
            r["final_velocity"].values,
            raw["final_velocity"].isel(member=i).values[: r.sizes["grain_all"]],
        )
        for i, r in enumerate(reruns)
    )
