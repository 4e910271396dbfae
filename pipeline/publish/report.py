"""The replication report: every claim the pipeline finds (``pipeline.publish.claims.found_claims``),
checked on the derived datasets, written as Markdown to ``<paths.out>/replication_report.md``, as
HTML beside it (``replication_report.html``) and machine-readable (``claims.json``: status, value,
uncertainty, tolerance of each claim).

For each claim the report gives the paper's words (quoted), the measured value with its
uncertainty, the expected value, the tolerance and its reason, pass / fail / not evaluated, and
the figure it belongs to.  The report passes only when every claim passes or differs from the
paper in a documented way: a claim whose data is missing is "not evaluated" and fails the report;
a claim marked "DIFFERS FROM PAPER (documented)" prints the documented explanation
(``Claim.differs``) and our own finding (``Claim.finding``), which must hold.

Command line: ``python -m pipeline --data DIR --out DIR report`` (exit status 1 unless it passes).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from datetime import UTC, datetime
from pathlib import Path

import yaml

from pipeline.publish import html
from pipeline.publish.claims import (
    KINDS,
    Claim,
    ClaimResult,
    Measurement,
    PeerResult,
    below_upper,
    evaluate_claims,
    exceeds_lower,
    figure_png,
)
from pipeline.publish.claims_record import CLAIMS_NAME, all_choices, claims_record
from pipeline.publish.robustness_text import (
    choice_text,
    robustness_table,
    robustness_text,
    robustness_verdict,
)
from pipeline.publish.text import cell, number
from pipeline.store import atomic, provenance
from pipeline.workflow import targets
from pipeline.workflow.paths import REPO, Paths

REPORT_NAME = "replication_report.md"
HTML_REPORT_NAME = "replication_report.html"
STATUS_TEXT = {
    "pass": "PASS",
    "differs": "DIFFERS FROM PAPER (documented)",
    "fail": "FAIL",
    "not evaluated": "NOT EVALUATED",
}


def value_with_uncertainty(m: Measurement) -> str:
    """``value ± uncertainty unit`` with the value given to the uncertainty's first digit
    (at most 17 significant digits; 4 when the uncertainty is 0 or unknown)."""
    v, u = m.value, m.uncertainty
    unit = "" if m.unit in ("", "1") else f" {m.unit}"
    if not math.isfinite(v):
        return f"{v}{unit}"
    if not (math.isfinite(u) and u > 0):
        return f"{number(v, 4)}{unit}" + ("" if u == 0 else " ± ?")
    if v == 0:
        return f"0 ± {number(u, 1)}{unit}"
    sig = math.floor(math.log10(abs(v))) - math.floor(math.log10(u)) + 1
    sig = min(max(sig, 1), 17)
    if 1e-3 <= abs(v) < 1e5:
        decimals = max(sig - 1 - math.floor(math.log10(abs(v))), 0)
        text = f"{v:.{decimals}f}"
    else:
        text = f"{v:.{sig - 1}e}"
    return f"{text} ± {number(u, 1)}{unit}"


def expected_digits(m: Measurement) -> int:
    """Significant digits that show the expected value finer than its tolerance: 6, or two
    more than the tolerance needs when it is small relative to the value (at most 17)."""
    if m.expected is None or m.tolerance is None or not (m.tolerance > 0 and m.expected != 0):
        return 6
    if not (math.isfinite(m.expected) and math.isfinite(m.tolerance)):
        return 6
    return min(max(6, math.ceil(math.log10(abs(m.expected) / m.tolerance)) + 2), 17)


def expected_text(claim: Claim, m: Measurement | None) -> str:
    shown = number(m.expected, expected_digits(m)) if m is not None and m.expected is not None else None
    if claim.expected_text and shown is not None:
        return f"{claim.expected_text} ({shown})"
    if claim.expected_text:
        return claim.expected_text
    return shown if shown is not None else "—"


def deviation_text(m: Measurement | None, check: Callable[[Measurement], bool] | None = None) -> str:
    """What the check compared: ``|measured − expected| ≤ tolerance`` (``d ≤ tol``), or the
    accepted interval of the value (``≥ lo``, ``≤ hi``, ``in [lo, hi]``; ``> lo`` and ``< hi``
    for the strict checks ``exceeds_lower`` and ``below_upper``)."""
    if m is None:
        return "—"
    if m.expected is not None and m.tolerance is not None:
        if not math.isfinite(m.value):
            return f"value {m.value}; tolerance {number(m.tolerance, 2)}"
        d = abs(m.value - m.expected)
        rel = "≤" if d <= m.tolerance else ">"
        return f"|Δ| = {number(d, 2)} {rel} {number(m.tolerance, 2)}"
    if m.lower is not None and m.upper is not None:
        return f"value in [{number(m.lower, 3)}, {number(m.upper, 3)}]"
    if m.lower is not None:
        return f"value {'>' if check is exceeds_lower else '≥'} {number(m.lower, 3)}"
    if m.upper is not None:
        return f"value {'<' if check is below_upper else '≤'} {number(m.upper, 3)}"
    return "—"


PEER_TEXT = {
    "agrees": "agrees",
    "disagrees": "**DISAGREES**",
    "not run": "not run",
    "not evaluated": "NOT EVALUATED",
}
"""How the report writes a :class:`PeerResult`'s status."""


def peer_codes(results: Sequence[ClaimResult]) -> list[str]:
    """The other codes that check some claim, in order of appearance (the report's extra columns)."""
    return list(dict.fromkeys(p.check.code for r in results for p in r.peers))


def peer_cell(r: ClaimResult, code: str) -> str:
    """The summary cell of ``code``'s check of a claim: its value and agreement, or why none."""
    found = [p for p in r.peers if p.check.code == code]
    if not found:
        return "—"
    p = found[0]
    if p.measurement is None:
        return PEER_TEXT[p.status]
    return f"{value_with_uncertainty(p.measurement)}: {PEER_TEXT[p.status]}"


def peer_line(p: PeerResult) -> str:
    """The claim section's line for another code's check."""
    text = f"- **{p.check.code}:** {PEER_TEXT[p.status]}"
    m = p.measurement
    if m is not None:
        text += (
            f"; {p.check.code} {value_with_uncertainty(m)} (± its step error), this project "
            f"{number(m.expected, 9)}, {deviation_text(m)} (tolerance: {' '.join(p.check.tolerance_text.split())}; "
            f"data: {p.check.figure})"
        )
        if m.note:
            text += f"; {' '.join(m.note.split())}"
    elif p.reason:
        text += f": {' '.join(p.reason.split())}"
    return text


def summary_table(results: Sequence[ClaimResult]) -> list[str]:
    codes = peer_codes(results)
    lines = [
        "| Claim | Figure | Expected | Measured | Checked | Result |" + "".join(f" {c} |" for c in codes),
        "|---|---|---|---|---|---|" + "---|" * len(codes),
    ]
    for r in results:
        m = r.measurement
        measured = value_with_uncertainty(m) if m is not None else "—"
        lines.append(
            "| "
            + " | ".join(
                cell(x)
                for x in (
                    f"[{r.claim.id}](#{anchor(r.claim.id)})",
                    r.claim.figure,
                    expected_text(r.claim, m),
                    measured,
                    deviation_text(m, r.claim.check),
                    f"**{STATUS_TEXT[r.status]}**",
                    *(peer_cell(r, c) for c in codes),
                )
            )
            + " |"
        )
    return lines


def failing(results: Sequence[ClaimResult]) -> list[ClaimResult]:
    """The claims that fail the report: neither passed nor a documented difference, or another
    code's check of one disagrees or fails to evaluate (one that did not run is no failure)."""
    return [r for r in results if not (r.ok and all(p.ok for p in r.peers))]


def report_ok(results: Sequence[ClaimResult]) -> bool:
    """Some claim was evaluated and none fails the report (:func:`failing`)."""
    return bool(results) and not failing(results)


INVENTORY_KEYS = {"section", "text", "claims", "not_testable", "note"}


def load_inventory(folder: Path, name: str) -> list[dict[str, object]]:
    """The collection's inventory of assertions: the YAML list at ``folder / name`` (empty list
    when ``name`` is empty).  Each row has ``section`` and ``text`` (the assertion, verbatim),
    and either ``claims`` (the ids of the claims that check it) or ``not_testable`` (why no
    claim can), optionally ``note``; a row breaking this raises ValueError naming it."""
    if not name:
        return []
    path = Path(folder) / name
    rows = yaml.safe_load(path.read_text(encoding="utf-8"))
    if not isinstance(rows, list):
        raise ValueError(f"{path}: the inventory must be a list of rows")
    for i, row in enumerate(rows):
        where = f"{path}: row {i + 1}"
        if not isinstance(row, dict) or not {"section", "text"} <= set(row) or set(row) - INVENTORY_KEYS:
            raise ValueError(f"{where}: needs section and text, allows only {sorted(INVENTORY_KEYS)}")
        if ("claims" in row) == ("not_testable" in row):
            raise ValueError(f"{where}: give either claims (a list of ids) or not_testable (a reason)")
        if "claims" in row and not (isinstance(row["claims"], list) and row["claims"]):
            raise ValueError(f"{where}: claims must be a non-empty list of claim ids")
    return rows


def inventory_lines(rows: Sequence[dict[str, object]], results: Sequence[ClaimResult]) -> list[str]:
    """The inventory as a Markdown section: its counts and one table row per assertion, the
    checking claims linked to their sections with their status (an id not among ``results`` is
    named, unlinked)."""
    if not rows:
        return []
    status = {r.claim.id: r.status for r in results}
    checked = [r for r in rows if "claims" in r]
    ids = {i for r in checked for i in r["claims"]}
    lines = [
        "## Inventory of the assertions",
        "",
        (
            f"{len(rows)} assertions, sentence by sentence: {len(checked)} checked by {len(ids)} claims, "
            f"{len(rows) - len(checked)} not testable here (the reason is given)."
        ),
        "",
        "| # | Section | Assertion | Checked by |",
        "|---|---|---|---|",
    ]
    for k, r in enumerate(rows, 1):
        if "claims" in r:
            how = ", ".join(
                f"[{i}](#{anchor(str(i))}) ({STATUS_TEXT[status[str(i)]].lower()})"
                if str(i) in status
                else f"{i} (not among the claims reported)"
                for i in r["claims"]
            )
        else:
            how = f"not testable here: {r['not_testable']}"
        if r.get("note"):
            how += f"; {r['note']}"
        text = " ".join(str(r["text"]).split())
        lines.append(f"| {k} | {cell(str(r['section']))} | {cell('“' + text + '”')} | {cell(how)} |")
    return [*lines, ""]


def anchor(claim_id: str) -> str:
    """The Markdown heading anchor of a claim's section (GitHub style)."""
    return "claim-" + "".join(ch if ch.isalnum() or ch == "-" else "-" for ch in claim_id.lower())


def claim_section(r: ClaimResult, out_dir: Path, paths) -> list[str]:
    c, m = r.claim, r.measurement
    lines = [f'<a id="{anchor(c.id)}"></a>', f"### {c.id}: {STATUS_TEXT[r.status]}", ""]
    lines += [f"> “{' '.join(c.paper_words.split())}”", ">"]
    lines += [f"> — {c.where}" if c.where else "> — the paper", ""]
    if m is not None:
        lines.append(f"- **Measured:** {value_with_uncertainty(m)}")
        lines.append(f"- **Expected:** {expected_text(c, m)}")
        lines.append(f"- **Checked:** {deviation_text(m, c.check)}")
    lines.append(f"- **Tolerance:** {' '.join(c.tolerance_text.split())}")
    lines.append(f"- **Kind:** {kind_text(c)}")
    for name, ch in all_choices(c).items():
        tried = ", ".join(choice_text(v) for v in ch.values)
        lines.append(
            f"- **Analysis choice** `{name}` = {choice_text(ch.value)} (reasonable: {tried}): "
            f"{' '.join(ch.reason.split())}"
        )
    if r.robustness is not None and r.robustness.trials:
        lines.append(f"- **Robustness:** {robustness_text(r)}")
    png = figure_png(paths, c.figure) if c.figure != "all" else None
    fig = (
        f"[{c.figure}]({png.relative_to(out_dir)})"
        if png is not None and png.is_relative_to(out_dir)
        else c.figure
    )
    lines.append(f"- **Figure:** {fig}")
    if m is not None and m.note:
        lines.append(f"- **Note:** {' '.join(m.note.split())}")
    if c.differs:
        lines.append(f"- **Differs from the paper (documented):** {' '.join(c.differs.split())}")
    if c.finding is not None:
        lines += finding_lines(r)
    if r.reason:
        lines.append(f"- **Why {STATUS_TEXT[r.status].lower()}:** {' '.join(r.reason.split())}")
    lines += [peer_line(p) for p in r.peers]
    lines.append("")
    return lines


def kind_text(c: Claim) -> str:
    if c.kind == "by construction":
        return f"by construction ({' '.join(c.construction.split())})"
    if c.kind == "physics":
        return f"physics (bite test: `{c.bite}`)" if c.bite else "physics (no bite test yet)"
    return c.kind or "not stated"


def headline_lines(results: Sequence[ClaimResult]) -> list[str]:
    """Counts per kind, robust / fragile / ambiguous counts, and every claim that is not robust
    with where it flips (a small table each)."""
    kinds = {k: sum(r.claim.kind == k for r in results) for k in KINDS}
    unstated = sum(not r.claim.kind for r in results)
    bitten = sum(r.claim.kind == "physics" and bool(r.claim.bite) for r in results)
    verdicts = {
        v: sum(robustness_verdict(r) == v for r in results) for v in ("robust", "fragile", "ambiguous")
    }
    without = sum(r.robustness is not None and not r.robustness.trials for r in results)
    lines = [
        "**What the claims can detect:** "
        + ", ".join(f"{n} {k}" for k, n in kinds.items())
        + (f", {unstated} not stated" if unstated else "")
        + f"; {bitten} of the {kinds['physics']} physics claims have a bite test showing them fail on a wrong model"
        + " (physics: could fail on a wrong model, a bite test shows it; numerics: accuracy, conservation, "
        "convergence; by construction: true for any model of this form, so it tests the analysis).",
        "",
        f"**Robustness across the declared analysis choices** (each varied over its declared values, one at a "
        f"time, from the cached derived data): {verdicts['robust']} robust ({without} of them have no choice "
        f"to vary), {verdicts['fragile']} fragile, {verdicts['ambiguous']} ambiguous (a documented difference "
        "that holds on some readings or choices and fails on others)"
        + (
            f", {len(results) - sum(verdicts.values())} not evaluated."
            if len(results) > sum(verdicts.values())
            else "."
        ),
        "",
    ]
    shaky = [r for r in results if robustness_verdict(r) in ("fragile", "ambiguous")]
    if shaky:
        lines += ["### Claims that are not robust", ""]
        for r in shaky:
            lines += [f"- [{r.claim.id}](#{anchor(r.claim.id)}): {robustness_text(r)}", ""]
            lines += robustness_table(r) + [""]
    return lines


def finding_lines(r: ClaimResult) -> list[str]:
    """Our own finding of a claim that documents a disagreement: its words, measurement and
    outcome."""
    f, fm = r.claim.finding, r.finding
    if f is None:
        return []
    outcome = {True: "holds", False: "FAILS", None: "not evaluated"}[r.finding_passed]
    text = f"- **Our finding ({outcome}):** {' '.join(f.text.split())}"
    if fm is not None:
        text += (
            f"; measured {value_with_uncertainty(fm)}, expected {number(fm.expected, 6)}, "
            f"{deviation_text(fm, f.check)} ({' '.join(f.tolerance_text.split())})"
        )
    return [text]


UNCOMMITTED = "(uncommitted changes)"
"""What the header says after the commit when the report was written from a changed tree."""


def render(
    results: Sequence[ClaimResult],
    paths: Paths,
    stamp: str | None = None,
    citation: str | None = None,
    intro: str | None = None,
) -> str:
    """The report as Markdown text; ``citation`` and ``intro`` (the units) default to the
    collection module's."""
    figures = targets.collection(paths)
    citation = figures.citation if citation is None else citation
    intro = figures.intro if intro is None else intro
    try:
        inventory = load_inventory(figures.folder, figures.inventory)
        missing_inventory = ""
    except FileNotFoundError as exc:
        inventory, missing_inventory = [], f"The inventory of the assertions is missing: {exc}"
    out_dir = Path(paths.out)
    counts = {s: sum(r.status == s for r in results) for s in STATUS_TEXT}
    ok = report_ok(results)
    peers = [p for r in results for p in r.peers]
    peer_counts = {s: sum(p.status == s for p in peers) for s in PEER_TEXT}
    version = provenance.code_version(REPO)
    stamp = stamp or datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "# Replication report",
        "",
        f"*{citation}*",
        "",
        (
            f"Generated {stamp} from the derived datasets under `{shown_folder(paths.data)}`; code commit "
            f"`{version['commit'][:12]}`{' ' + UNCOMMITTED if version['dirty'] else ''}."
        ),
        "",
        f"Environment: {environment_text(provenance.lock_status(REPO))}.",
        "",
        f"Machine: {machine_text(provenance.machine())}.",
        "",
        intro,
        "",
        (
            f"**Result: {'PASS' if ok else 'FAIL'}**: {counts['pass']} passed, {counts['fail']} failed, "
            f"{counts['not evaluated']} not evaluated, of {len(results)} claims; "
            f"{counts['differs']} {'differs' if counts['differs'] == 1 else 'differ'} from the paper in a "
            "documented way "
            "(a claim not evaluated counts as a failure, a documented difference whose own finding "
            "holds does not)."
            + (
                f" Other codes: {peer_counts['agrees']} checks agree, {peer_counts['disagrees']} disagree, "
                f"{peer_counts['not evaluated']} not evaluated, {peer_counts['not run']} not run here "
                "(a disagreement fails the report, a code that did not run does not)."
                if peers
                else ""
            )
        ),
        "",
        *headline_lines(results),
        "## Summary",
        "",
        *summary_table(results),
        "",
        "## Claims",
        "",
    ]
    for r in results:
        lines += claim_section(r, out_dir, paths)
    lines += inventory_lines(inventory, results) or ([missing_inventory, ""] if missing_inventory else [])
    lines += [
        "---",
        "",
        (
            "Regenerate: `python -m pipeline --data DATA --out OUT report`; the claims are "
            "defined in the figure modules (`figures/*.py`, `CLAIMS`) and asserted by `paper_checks/`."
        ),
        "",
    ]
    return "\n".join(lines)


def shown_folder(folder: Path) -> str:
    """A data folder as the page and report show it: relative to the repository when inside it,
    else its name only (a published page carries no machine paths)."""
    folder = Path(folder).resolve()
    if folder.is_relative_to(REPO):
        return folder.relative_to(REPO).as_posix() or "."
    return f"…/{folder.name}"


def environment_text(status: str) -> str:
    """The report's words for :func:`pipeline.store.provenance.lock_status`."""
    lock = f"`{provenance.LOCK_FILE}`"
    if status == "yes":
        return f"the installed packages match the lock {lock}"
    if status == "no lock":
        return f"no lock file {lock} to compare the installed packages with"
    return f"the installed packages do not match the lock {lock} ({status.removeprefix('no: ')})"


def machine_text(machine: dict[str, str]) -> str:
    """The report's words for :func:`pipeline.store.provenance.machine` (the machine that wrote it;
    each dataset records its own in the same attributes)."""
    return (
        f"CPU {machine['machine_cpu']}; numpy SIMD {machine['numpy_simd']}; numba compiled for "
        f"{machine['numba_target']}; OpenBLAS kernel {machine['blas_kernel']}"
    )


def write_report(paths, claims: Sequence[Claim] | None = None, compute: bool = True) -> tuple[Path, bool]:
    """Evaluate the claims on the derived datasets under ``paths`` (a ``Paths``; cached or
    computed) and write ``paths.out / "replication_report.md"``.  Returns (path, every claim
    passed or differs in a documented way)."""
    results = evaluate_claims(paths, claims, compute=compute)
    return write_results(results, paths)


def write_results(results: Sequence[ClaimResult], paths) -> tuple[Path, bool]:
    """Write the report of already evaluated ``results`` as Markdown, as HTML beside it, and the
    claims as ``claims.json``; returns (the Markdown's path, every claim passed or differs in a
    documented way)."""
    out = Path(paths.out)
    text = render(results, paths)
    record = {"claims": claims_record(results)}
    atomic.write_text(out / CLAIMS_NAME, json.dumps(record, indent=1, ensure_ascii=False) + "\n")
    atomic.write_text(out / HTML_REPORT_NAME, html.document_html("Replication report", text))
    path = atomic.write_text(out / REPORT_NAME, text)
    return path, report_ok(results)
