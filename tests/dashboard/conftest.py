"""Fixtures of the dashboard's tests: a server in a thread, and headless Chromium.

The browser is Debian's ``chromium`` with its ``chromium-driver`` (``make test`` installs
them when they are missing), driven by Selenium; nothing is downloaded.
"""

from __future__ import annotations

import shutil

import pytest


def _binary(*names: str) -> str | None:
    return next((p for p in map(shutil.which, names) if p), None)


@pytest.fixture(scope="module")
def chrome():
    """A headless Chromium session (module-wide)."""
    webdriver = pytest.importorskip("selenium.webdriver")
    browser, driver = _binary("chromium", "chromium-browser"), _binary("chromedriver")
    if browser is None or driver is None:
        pytest.skip("needs Debian's chromium and chromium-driver (make test installs them as "
                    "root or with password-less sudo)")
    opts = webdriver.ChromeOptions()
    opts.binary_location = browser
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1400,1100", "--disable-extensions"):  # fmt: skip
        opts.add_argument(arg)
    from selenium.webdriver.chrome.service import Service

    session = webdriver.Chrome(service=Service(driver), options=opts)
    session.set_page_load_timeout(60)
    yield session
    session.quit()


@pytest.fixture(scope="module")
def server():
    """The dashboard on a free port of 127.0.0.1, nothing opened."""
    from rrs.dashboard.config import DashboardConfig
    from rrs.dashboard.server import BackgroundServer

    with BackgroundServer(DashboardConfig(port=0)) as srv:
        yield srv
