"""The editor under its real Content-Security-Policy (the other browser tests bypass it, see
tests/conftest.py): it loads, realises and plays an example with no policy violation."""

from __future__ import annotations

import time

import pytest
from test_web_support import example, live_server, web_build  # noqa: F401  (fixtures)

pytestmark = pytest.mark.e2e


def _until(page, predicate: str, timeout: float = 30.0) -> None:
    """Poll a function in the page (page.evaluate of a function needs no eval, unlike string predicates)."""
    end = time.monotonic() + timeout
    while not page.evaluate(predicate):
        assert time.monotonic() < end, f"timed out waiting for {predicate}"
        time.sleep(0.1)


def test_the_editor_plays_under_its_policy(browser, live_server):  # noqa: F811
    page = browser.new_page(viewport={"width": 1400, "height": 860}, bypass_csp=False)
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("console", lambda m: errors.append(m.text) if "Content Security Policy" in m.text else None)
    page.add_init_script("window.__csp = []; document.addEventListener('securitypolicyviolation', "
                         "e => window.__csp.push(e.violatedDirective + ' ' + e.blockedURI));")
    response = page.goto(f"{live_server}/")
    assert "script-src 'self'" in response.headers["content-security-policy"]
    try:
        _until(page, "() => !!(window.mmsEditor && window.mmsEditor.player.avatar)")
        page.click("[data-tab=text]")
        page.fill("textarea.csv-text", example("HandReloc-INDEX-X9.mms.csv"))
        _until(page, "() => window.mmsEditor.state.realized >= 1")
        _until(page, "() => !window.mmsEditor.player.paused || window.mmsEditor.player.currentTime > 0")
        assert page.evaluate("() => window.__csp") == []
    finally:
        page.close()
    assert not errors, errors
