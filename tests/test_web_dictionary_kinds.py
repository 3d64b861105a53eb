"""The editor's dictionary browser labels each gloss recorded or synthetic, with its source."""

from __future__ import annotations

import pytest
from test_web_support import live_server, web_build  # noqa: F401  (fixtures)

pytestmark = pytest.mark.e2e


def test_browser_shows_recorded_or_synthetic_and_the_source(browser, live_server):  # noqa: F811
    page = browser.new_page(viewport={"width": 1400, "height": 860})
    try:
        page.goto(f"{live_server}/")
        page.wait_for_selector(".dict-item", timeout=30_000)
        page.fill(".dict-search", "fa:")  # the finger alphabet: recorded letters and the synthetic SCH
        page.wait_for_selector('.dict-item[data-gloss="fa:A"]')
        letter = page.locator('.dict-item[data-gloss="fa:A"] .dict-kind')
        assert letter.inner_text() == "rec" and "recorded" in letter.get_attribute("class")
        assert "spoken-to-signed 0.4.0" in letter.get_attribute("title")
        assert "MIT" in letter.get_attribute("title")
        sch = page.locator('.dict-item[data-gloss="fa:SCH"] .dict-kind')
        assert sch.inner_text() == "syn" and "synthetic" in sch.get_attribute("title")
        counts = page.evaluate("""() => [...document.querySelectorAll('.dict-kind')]
            .reduce((n, e) => (n[e.textContent] = (n[e.textContent] || 0) + 1, n), {})""")
        assert counts == {"rec": 30, "syn": 1}
    finally:
        page.close()
