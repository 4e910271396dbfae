"""Headless Chromium through selenium (Debian's ``chromium`` and ``chromium-driver``).

Without a browser, a driver or selenium the tests are skipped with a message saying what to
install; ``.ci/run`` installs them, so CI runs these checks.  ``CHROMIUM`` / ``CHROMEDRIVER``
(environment) name other binaries."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator

import pytest

BROWSERS = ("chromium", "chromium-browser", "google-chrome")
DRIVERS = ("chromedriver", "chromium-driver")
INSTALL = (
    "apt-get install chromium chromium-driver (.ci/run does), and pip install selenium (nox -s browser does)"
)


def _which(env: str, names: tuple[str, ...]) -> str | None:
    named = os.environ.get(env)
    if named:
        return shutil.which(named)
    return next((p for p in map(shutil.which, names) if p), None)


@pytest.fixture(scope="session")
def driver() -> Iterator[object]:
    """A headless Chromium, or a skip saying what is missing."""
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip(f"selenium is not installed; {INSTALL}")
    browser, chromedriver = _which("CHROMIUM", BROWSERS), _which("CHROMEDRIVER", DRIVERS)
    if browser is None or chromedriver is None:
        pytest.skip(f"no {'chromium' if browser is None else 'chromedriver'} on PATH; {INSTALL}")
    options = webdriver.ChromeOptions()
    options.binary_location = browser
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"):
        options.add_argument(arg)
    options.add_argument("--window-size=1280,2000")
    d = webdriver.Chrome(service=Service(executable_path=chromedriver), options=options)
    try:
        yield d
    finally:
        d.quit()
