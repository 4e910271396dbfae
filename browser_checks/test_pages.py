"""The HTML pages in a real browser: every image has loaded (``naturalWidth > 0``), every link
resolves (a local file exists, an anchor exists in its page), and a screenshot of the figure
page is saved to ``figures/out/screenshot.png``.

The page of the run (``figures/out/index.html``, written by ``nox -s figures``) and the
committed snapshot (``docs/snapshot/index.html``, which must work on a fresh clone) are both
checked, with the replication reports they link."""

from __future__ import annotations

from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

from pipeline.workflow.paths import OUT, REPO

PAGES = {
    "run": OUT / "index.html",
    "snapshot": REPO / "docs" / "snapshot" / "index.html",
}
SCREENSHOT = OUT / "screenshot.png"

_IMAGES = "return Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth]);"
_LINKS = "return Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href'));"
_IDS = "return Array.from(document.querySelectorAll('[id], a[name]')).map(e => e.id || e.name);"


def _open(driver, page: Path) -> None:
    if not page.is_file():
        pytest.fail(f"{page} is missing: run `nox -s figures` (or `python -m pipeline gallery`) first")
    driver.get(page.resolve().as_uri())
    driver.execute_script("return document.readyState")


def _ids(driver, page: Path, cache: dict[Path, set[str]]) -> set[str]:
    if page not in cache:
        _open(driver, page)
        cache[page] = set(driver.execute_script(_IDS))
    return cache[page]


def _broken_links(driver, page: Path) -> list[str]:
    """Every link of ``page`` that does not resolve: a missing local file or anchor."""
    _open(driver, page)
    hrefs = driver.execute_script(_LINKS)
    ids: dict[Path, set[str]] = {page: set(driver.execute_script(_IDS))}
    broken = []
    for href in hrefs:
        parts = urlsplit(href)
        if parts.scheme in ("http", "https", "mailto"):
            continue  # outside links are not followed (CI reaches only package registries)
        target = (page.parent / unquote(parts.path)).resolve() if parts.path else page
        if not target.is_file():
            broken.append(f"{href}: no file {target.name}")
        elif parts.fragment and target.suffix == ".html":
            if unquote(parts.fragment) not in _ids(driver, target, ids):
                broken.append(f"{href}: no anchor #{parts.fragment} in {target.name}")
    return broken


@pytest.mark.parametrize("which", sorted(PAGES))
def test_every_image_loads(driver, which: str) -> None:
    page = PAGES[which]
    _open(driver, page)
    images = driver.execute_script(_IMAGES)
    assert images, f"{page}: no images"
    failed = [src for src, complete, width in images if not (complete and width > 0)]
    assert not failed, f"{page}: images that did not load: {failed}"
    print(f"{which}: {len(images)} images loaded")


@pytest.mark.parametrize("which", sorted(PAGES))
def test_every_link_resolves(driver, which: str) -> None:
    page = PAGES[which]
    broken = _broken_links(driver, page)
    broken += _broken_links(driver, page.parent / "replication_report.html")
    assert not broken, f"{page}: links that do not resolve: {broken}"


def test_screenshot(driver) -> None:
    _open(driver, PAGES["run"])
    height = driver.execute_script("return document.documentElement.scrollHeight")
    driver.set_window_size(1280, min(int(height), 16000))
    assert driver.save_screenshot(str(SCREENSHOT)), "the screenshot was not written"
    assert SCREENSHOT.stat().st_size > 10_000
    print(f"screenshot: {SCREENSHOT.relative_to(REPO)} ({SCREENSHOT.stat().st_size / 1e3:.0f} kB)")
