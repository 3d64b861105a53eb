"""The browser the end-to-end tests use offers WebGL2 (software) here."""

import pytest

pytestmark = pytest.mark.e2e


def test_webgl2_available(browser):
    page = browser.new_page()
    page.set_content("<canvas id=c></canvas>")
    ok = page.evaluate("() => !!document.getElementById('c').getContext('webgl2')")
    page.close()
    assert ok
