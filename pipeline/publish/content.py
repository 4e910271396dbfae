"""The figure page's content, built once (:func:`pipeline.publish.page.build`) and rendered as
Markdown (:func:`pipeline.publish.page.to_markdown`) and as HTML
(:func:`pipeline.publish.html.page_html`).  Text fields hold Markdown."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ClaimLink:
    """A claim named on the page: its id, its anchor in the replication report and its status
    from the report's ``claims.json`` (``"unknown"`` when the report has not been written), and
    other codes' checks of it (``peers``, from the same file)."""

    id: str
    anchor: str
    status: str = "unknown"
    peers: str = ""  # other codes' checks of it, e.g. "LAMMPS: agrees" ("" when none)


@dataclass(frozen=True)
class Section:
    """One figure's section; ``image`` is None when the figure is not drawn (``draw_hint`` says
    how to draw it); ``scene``, ``numbers`` and ``made`` are Markdown lines."""

    heading: str
    anchor: str
    image: str | None
    draw_hint: str
    caption_label: str
    caption: str
    scene: tuple[str, ...]
    numbers: tuple[str, ...]
    made: str
    claims: tuple[ClaimLink, ...]


@dataclass(frozen=True)
class Page:
    """The whole page: header lines (Markdown), the figures' sections and the footer;
    ``link_dir`` prefixes the links to the report."""

    title: str
    citation: str
    generated: str
    intro: str
    sections: tuple[Section, ...]
    footer: str
    link_dir: str = ""
    by_kind: tuple[str, ...] = ()  # Markdown lines: the claims grouped by what they can detect
