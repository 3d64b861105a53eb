"""The editor's dictionary browser with the HamNoSys vocabulary: search by German word, SignWriting and
HamNoSys beside the preview (real server, real Chromium)."""

from __future__ import annotations

import threading

import pytest
from test_web_support import web_build  # noqa: F401  (fixture)

from converter.hamnosys.vocabulary import ASSET_FOLDER


@pytest.fixture(scope="module")
def hamnosys_server(web_build):  # noqa: F811
    from werkzeug.serving import make_server

    from server import create_app

    app = create_app({"web_dist": str(web_build), "dictionary": str(ASSET_FOLDER)})
    httpd = make_server("127.0.0.1", 0, app, threaded=True)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{httpd.server_port}"
    httpd.shutdown()


def test_search_by_german_word_shows_signwriting_and_hamnosys(browser, hamnosys_server):
    page = browser.new_page(viewport={"width": 1400, "height": 860})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        page.goto(f"{hamnosys_server}/")
        page.wait_for_function("window.mmsEditor && window.mmsEditor.player.avatar", timeout=30_000)
        page.wait_for_selector(".dict-item")
        page.fill(".dict-search", "schlüssel")
        items = page.locator(".dict-item")
        assert items.count() >= 1
        assert "SCHLÜSSEL" in page.locator(".dict-item .dict-gloss").all_inner_texts()
        page.click('.dict-item[data-gloss="SCHLÜSSEL"] button[title^="Preview"]')
        page.wait_for_selector(".dict-detail .dict-sw svg", timeout=15_000)
        assert page.locator(".dict-detail .dict-ham").inner_text().startswith("finger2 ")
        assert "schlüssel" in page.locator(".dict-detail .dict-words").inner_text()
        # the SignWriting fonts come from the player's own server, never from elsewhere
        faces = page.evaluate("""() => [...document.querySelectorAll('style')].map((s) => s.textContent)
            .filter((t) => t.includes('SuttonSignWritingLine')).join(' ')""")
        urls = [u.split('")')[0] for u in faces.split('url("')[1:]]
        assert urls and all(not u.startswith("http") or u.startswith(hamnosys_server) for u in urls), urls
    finally:
        page.close()
    assert not errors, errors
