"""The figure page: every figure found beside its caption and the numbers measured for it,
written as Markdown to ``<paths.out>/index.md`` and as HTML to ``index.html`` beside it (next to
the ``<name>.png`` files they link).  The content is built once (:func:`build`, a :class:`Page`
of :class:`Section` s) and rendered twice: :func:`to_markdown` and
:func:`pipeline.publish.html.page_html`.

For each figure (paper figures by number, then the supplementary ones; a figure with
``figure.peer`` only when its derived dataset is already cached) a section gives: the
image, its caption (``figure.caption``), what our scene is (read from its scenario file), the lines of its
``numbers`` (read from the derived dataset, cached or computed through
:func:`pipeline.workflow.stages.analyse_figure`) and links to its claims in the replication
report.  The page only reads: every number is computed by a figure's analysis.

Command line: ``python -m pipeline --data DIR --out DIR gallery`` (``nox -s figures`` runs it).
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

import xarray as xr

from pipeline.engine.simulate import resolve_dt
from pipeline.publish import html
from pipeline.publish.claims import KINDS, Claim, found_claims
from pipeline.publish.claims_record import CLAIMS_NAME, read_claims
from pipeline.publish.content import ClaimLink, Page, Section
from pipeline.publish.report import REPORT_NAME, anchor, shown_folder
from pipeline.publish.text import MISSING, cell
from pipeline.scenes.scenario import Scenario
from pipeline.store import atomic, provenance
from pipeline.workflow import stages, targets
from pipeline.workflow.figures import Collection, Figure
from pipeline.workflow.paths import REPO, Paths, options

PAGE_NAME = "index.md"
HTML_PAGE_NAME = "index.html"


# ------------------------------------------------------------------------------ the scene


def short(x: float) -> str:
    """A step or tolerance, 3 significant digits: ``0.0109``, ``1e-4``, ``5e-5``."""
    if x == 0 or 1e-3 <= abs(x) < 1e4:
        return f"{x:.3g}"
    mant, exp = f"{x:.2e}".split("e")
    mant = mant.rstrip("0").rstrip(".")
    return f"{mant}e{int(exp)}"


def method_text(scene, absolute: bool = True) -> str:
    """Integrator and step of a scene: absolute dt, or dt_natural (a fraction of the natural time
    A/v0) with, when ``absolute``, its value in time units."""
    m = scene.method
    if m.integrator == "dop853":
        return f"dop853 (adaptive, rtol {short(m.rtol)})"
    if m.dt is not None:
        return f"{m.integrator}, dt = {short(m.dt)}"
    if not absolute:
        return f"{m.integrator}, dt = {short(m.dt_natural)} A/v0"
    return f"{m.integrator}, dt = {short(m.dt_natural)} A/v0 = {short(resolve_dt(scene))}"


def methods_text(scenes: Sequence) -> str:
    """The methods of a group's runs: each distinct one, or their dt_natural when the absolute
    step varies with the sweep (v0, P, m), or just the integrators of a long ladder."""
    for absolute in (True, False):
        texts = _unique([method_text(s, absolute) for s in scenes])
        if len(texts) <= 3:
            return "; ".join(texts)
    return f"{len(texts)} settings of " + ", ".join(_unique([s.method.integrator for s in scenes]))


def _values_text(values: Sequence[object]) -> str:
    if not values:
        return ""
    if all(isinstance(v, (int, float)) for v in values):
        shown = [short(float(v)) for v in values]
        return ", ".join(shown) if len(shown) <= 5 else f"{shown[0]}, {shown[1]}, …, {shown[-1]}"
    return f"{len(values)} labelled settings"


def _stop_text(scene) -> str:
    s = scene.stop
    if s.front_contact is not None:
        return f"until the front passes contact {s.front_contact}"
    return f"to t = {s.time:g}"


def _unique(items: Sequence[str]) -> list[str]:
    return list(dict.fromkeys(items))


def _join(values: Sequence[str], most: int = 3) -> str:
    """Distinct values joined with "/" (or "first … last" when there are more than ``most``)."""
    values = _unique(values)
    return "/".join(values) if len(values) <= most else f"{values[0]} … {values[-1]}"


def _description(group) -> str:
    """A group's description: the scene's own (before the sweep), or the members' when the sweep
    does not change it; the group's name when a sweep sets it per member and there is no other."""
    if group.base is not None and group.base.description:
        return group.base.description
    texts = _unique([m.scene.description for m in group.members])
    return texts[0] if len(texts) == 1 and texts[0] else group.name


def _velocities_text(velocities: Sequence[float]) -> str:
    """The strikers' velocities: one number when all alike, else each in striker order
    (striker 1, the first to hit, first)."""
    if len(set(velocities)) == 1:
        return f"{velocities[0]:g}"
    return ", ".join(f"{v:g}" for v in velocities) + " (striker 1 first)"


def scene_lines(scenario: Scenario) -> list[str]:
    """What our scene is: the file and, per scene group, its description, sweep, chain,
    strikers, integrator and step, and stop."""
    lines = [f"**Our scene** (`figures/{scenario.file.name}`):", ""]
    for name, g in scenario.groups.items():
        scenes = [m.scene for m in g.members]
        sweep = "; ".join(f"{d} = {_values_text(v)}" for d, v in g.dims.items())
        runs = f"{len(scenes)} run{'s' if len(scenes) > 1 else ''}" + (f" (sweep {sweep})" if sweep else "")
        lines.append(
            f"- `{name}`: {_description(g)}. {runs}; "
            f"{_join([str(s.chain.grains) for s in scenes])} grains, "
            f"{_join([str(s.strikers.count) for s in scenes])} striker(s) at "
            f"v0 = {_join([_velocities_text(s.strikers.velocities()) for s in scenes])}; "
            f"{methods_text(scenes)}; {_stop_text(scenes[0])}."
        )
    return lines


# ------------------------------------------------------------------------------- the page


def _made_line(ds: xr.Dataset) -> str:
    commit = str(ds.attrs.get("code_commit", ""))[:12]
    made = str(ds.attrs.get("history", "")).replace(" created", "")
    if not (commit or made):
        return ""
    dirty = " (uncommitted changes)" if str(ds.attrs.get("code_dirty", "0")) == "1" else ""
    return f"<sub>Derived dataset made {made or MISSING}, code `{commit or MISSING}`{dirty}.</sub>"


def _numbers_lines(fig: Figure, ds: xr.Dataset | None, why: str) -> list[str]:
    if ds is None:
        return [f"*Not available: {cell(why)}*"]
    try:
        return list(fig.numbers(ds)) if fig.numbers is not None else []
    except Exception as exc:  # noqa: BLE001 -- a derived variable renamed must not break the page
        return [f"*Could not read the numbers: {type(exc).__name__}: {cell(exc)}*"]


def _scene(fig: Figure) -> list[str]:
    try:
        return scene_lines(fig.scenario)
    except Exception as exc:  # noqa: BLE001
        return [f"*Scenario file could not be read: {type(exc).__name__}: {cell(exc)}*"]


def section(
    fig: Figure,
    ds: xr.Dataset | None,
    why: str,
    paths: Paths,
    image_dir: str = "",
    claims: Sequence[ClaimLink] = (),
) -> Section:
    """One figure's section: heading, image, caption, scene, numbers, claims."""
    drawn = (Path(paths.out) / f"{fig.name}.png").exists()
    return Section(
        heading=fig.heading,
        anchor=_heading_anchor(fig.heading),
        image=f"{image_dir}{fig.name}.png" if drawn else None,
        draw_hint=f"python -m pipeline{options(paths)} figure {fig.name}",
        caption_label="Paper" if fig.paper_figure is not None else "About",
        caption=" ".join(fig.caption.split()),
        scene=tuple(_scene(fig)),
        numbers=tuple(_numbers_lines(fig, ds, why)),
        made=_made_line(ds) if ds is not None else "",
        claims=tuple(claims),
    )


def load_derived(fig: Figure, paths: Paths, compute: bool = True) -> tuple[xr.Dataset | None, str]:
    """The derived dataset of a figure (cached, or computed when ``compute``) and '' -- or None
    and the reason it is missing."""
    try:
        return stages.load_derived(fig, paths, compute), ""
    except stages.NotCached as exc:
        return None, str(exc)
    except Exception as exc:  # noqa: BLE001 -- one broken figure must not hide the others
        return None, f"{type(exc).__name__}: {exc}"


def sections(paths: Paths, figures: Collection) -> list[tuple[Figure, xr.Dataset | None, str]]:
    """Every figure with its derived dataset (or the reason it is missing); a figure whose page
    shows only cached data (``figure.peer``: ``Figure.page_computes``) and is not cached is left out."""
    out = []
    for fig in figures.figures:
        ds, why = load_derived(fig, paths, compute=fig.page_computes)
        if ds is None and not fig.page_computes:
            continue
        out.append((fig, ds, why))
    return out


def build(
    paths: Paths,
    image_dir: str = "",
    stamp: str | None = None,
    loaded: Sequence[tuple[Figure, xr.Dataset | None, str]] | None = None,
) -> Page:
    """The page's content, once: ``image_dir`` is the prefix of the image and report links
    (``""`` for the page in ``paths.out``)."""
    figures = targets.collection(paths)
    loaded = sections(paths, figures) if loaded is None else loaded
    statuses = read_statuses(paths)
    peers = read_peer_statuses(paths)
    links: dict[str, list[ClaimLink]] = {}
    for c in found_claims(figures):
        links.setdefault(c.figure, []).append(
            ClaimLink(c.id, anchor(c.id), statuses.get(c.id, "unknown"), peers.get(c.id, ""))
        )
    version = provenance.code_version(REPO)
    stamp = stamp or datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    generated = (
        f"Generated {stamp} from the derived datasets under `{shown_folder(paths.data)}`; code commit "
        f"`{version['commit'][:12]}`{' (uncommitted changes)' if version['dirty'] else ''}."
    )
    return Page(
        title="Figures of the paper, replicated",
        citation=figures.citation,
        generated=generated,
        intro=figures.intro,
        sections=tuple(
            section(fig, ds, why, paths, image_dir, links.get(fig.name, ())) for fig, ds, why in loaded
        ),
        footer="Regenerate: `nox -s figures`, or `python -m pipeline --data DATA --out OUT gallery`.",
        link_dir=image_dir,
        by_kind=tuple(kind_lines(found_claims(figures), read_robustness(paths), f"{image_dir}{REPORT_NAME}")),
    )


KIND_MEANING = {
    "physics": "could fail on a wrong model (a bite test shows it failing)",
    "numerics": "accuracy, conservation, convergence",
    "by construction": "true for any model of this form: it tests the analysis, not the physics",
}


def kind_lines(claims: Sequence[Claim], robustness: dict[str, str], report_link: str) -> list[str]:
    """The claims grouped by kind, each with its robustness verdict from ``claims.json``."""
    lines = ["## Claims by what they can detect", ""]
    for kind in KINDS:
        these = [c for c in claims if c.kind == kind]
        lines += [f"**{kind.capitalize()}** ({len(these)}: {KIND_MEANING[kind]}):", ""]
        lines += [
            f"- [{c.id}]({report_link}#{anchor(c.id)}) ({robustness.get(c.id, 'robustness unknown')})"
            for c in these
        ]
        lines.append("")
    return lines


def read_peer_statuses(paths: Paths) -> dict[str, str]:
    """Each claim's other-code checks from ``claims.json`` ("LAMMPS: agrees"; {} without one)."""
    try:
        claims = read_claims(Path(paths.out) / CLAIMS_NAME)
    except (OSError, ValueError, KeyError):
        return {}
    return {
        c["id"]: "; ".join(f"{p['code']}: {p['status']}" for p in c["peers"])
        for c in claims
        if c.get("peers")
    }


def read_robustness(paths: Paths) -> dict[str, str]:
    """Each claim's robustness verdict from ``claims.json`` ({} without one)."""
    try:
        return {c["id"]: c["robustness"]["verdict"] for c in read_claims(Path(paths.out) / CLAIMS_NAME)}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def read_statuses(paths: Paths) -> dict[str, str]:
    """Each claim's status from the report's ``claims.json`` in ``paths.out`` ({} without one)."""
    try:
        return {c["id"]: c["status"] for c in read_claims(Path(paths.out) / CLAIMS_NAME)}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def _section_markdown(s: Section, report_link: str) -> list[str]:
    lines = [f"## {s.heading}", ""]
    if s.image is not None:
        lines += [f"![{s.heading}]({s.image})", ""]
    else:
        lines += [f"*Figure not drawn yet: `{s.draw_hint}`.*", ""]
    lines += [f"> **{s.caption_label}:** {s.caption}", ""]
    lines += [*s.scene, "", "**Measured**", "", *s.numbers, ""]
    if s.made:
        lines += [s.made, ""]
    if s.claims:
        links = ", ".join(
            f"[{c.id}]({report_link}#{c.anchor})" + (f" ({c.peers})" if c.peers else "") for c in s.claims
        )
        lines += [f"Checked in the replication report: {links}.", ""]
    return lines


def to_markdown(page: Page) -> str:
    """The page as Markdown (links to ``replication_report.md``): ``to_markdown(build(paths))``;
    ``build(paths, image_dir="out/")`` for a page in ``figures/``."""
    report_link = f"{page.link_dir}{REPORT_NAME}"
    lines = [
        f"# {page.title}",
        "",
        f"*{page.citation}*",
        "",
        f"{page.generated} Every claim is checked in the [replication report]({report_link}).",
        "",
        page.intro,
        "",
        *[f"- [{s.heading}](#{s.anchor})" for s in page.sections],
        "",
    ]
    for s in page.sections:
        lines += _section_markdown(s, report_link)
    lines += [*page.by_kind, "---", "", page.footer, ""]
    return "\n".join(lines)


def _heading_anchor(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, spaces to hyphens, punctuation dropped."""
    text = heading.strip().lower()
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" if ch == " " else "" for ch in text)


def write_gallery(paths: Paths) -> Path:
    """Write ``paths.out / "index.md"`` and, with the same content, ``index.html`` (each
    atomically: a temporary file of this process, renamed into place); return the Markdown's
    path.  Derived datasets are read from the cache or computed."""
    page = build(paths)
    atomic.write_text(Path(paths.out) / HTML_PAGE_NAME, html.page_html(page))
    return atomic.write_text(Path(paths.out) / PAGE_NAME, to_markdown(page))
