"""Saving a figure: one draw per written file, and the same bytes as matplotlib's own path."""

from __future__ import annotations

from pathlib import Path

import matplotlib.figure
import matplotlib.pyplot as plt
import pytest

from pipeline.publish.plotting import METADATA, OPTIONS, save_figure, spread_labels


def _figure() -> plt.Figure:
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1, 2], [0, 1, 4], label=r"$v^{3/2}$")
    ax.set_xlabel("time t")
    ax.legend()
    fig.tight_layout()  # leaves a placeholder layout engine, as every figure module's layout does
    return fig


def test_each_file_is_drawn_once_after_tight_layout(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    draws = []
    draw = matplotlib.figure.Figure.draw
    monkeypatch.setattr(matplotlib.figure.Figure, "draw", lambda self, r: draws.append(r) or draw(self, r))
    save_figure(_figure(), tmp_path / "f")
    assert len(draws) == 2  # PNG and PDF; matplotlib alone would draw each twice


def test_the_bytes_are_those_of_a_plain_savefig(tmp_path: Path) -> None:
    files = save_figure(_figure(), tmp_path / "once")
    fig = _figure()
    for f in files:
        plain = tmp_path / f"plain{f.suffix}"
        fig.savefig(plain, dpi=150, metadata=METADATA[f.suffix], **OPTIONS[f.suffix])
        assert f.read_bytes() == plain.read_bytes(), f.suffix
    plt.close(fig)


def test_labels_move_apart_keeping_their_order() -> None:
    ys = spread_labels([1.0, 1.01, 5.0, 0.99], gap=0.1)
    assert ys[3] < ys[0] < ys[1] < ys[2]  # the order of the heights is kept
    assert min(b - a for a, b in zip(sorted(ys), sorted(ys)[1:])) >= 0.1 - 1e-12
    assert ys[2] == 5.0  # a label far from the others stays put
    assert spread_labels([0.0, 1.0], gap=0.5) == [0.0, 1.0]
