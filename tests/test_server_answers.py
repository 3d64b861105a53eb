"""Answers kept for identical /api/realize requests (server/answers.py): the same bytes without
planning again, a different MMS or option computed anew, errors and a user's avatar never kept, and
the cache bounded in entries and bytes."""

from __future__ import annotations

import io
import json

import pytest

from converter.gltf import pack
from server import close_app, create_app
from server.answers import AnswerCache
from tests.gltf_build import build_humanoid

MMS = b"maingloss,duration,transition\nINDEX,0.4,0.2\nNICHT,0.5,0.2\n"
OTHER = b"maingloss,duration,transition\nINDEX,0.4,0.2\nNICHT,0.6,0.2\n"


@pytest.fixture()
def app(tmp_path):
    app = create_app({"work_dir": str(tmp_path)})
    yield app
    close_app(app)


def _realize(client, mms: bytes, query: str = "format=glb"):
    return client.post(f"/api/realize?{query}", data=mms, content_type="text/csv")


def _cache(app) -> AnswerCache:
    return app.extensions["mms_answers"]


def test_an_identical_request_gets_the_kept_answer(app):
    client = app.test_client()
    first = _realize(client, MMS)
    assert first.status_code == 200
    again = _realize(client, MMS)
    assert again.status_code == 200 and again.data == first.data
    assert again.headers["X-MMS-Warnings"] == first.headers["X-MMS-Warnings"]
    cache = _cache(app)
    assert (cache.hits, cache.misses, len(cache)) == (1, 1, 1)


@pytest.mark.parametrize(("mms", "query"), [(OTHER, "format=glb"), (MMS, "format=glb&fps=30"),
                                            (MMS, "format=glb&mirror=1"), (MMS, "format=bvh"),
                                            (MMS, "format=glb&ignore_gloss_duration=1")])
def test_another_mms_or_option_is_computed_anew(app, mms, query):
    client = app.test_client()
    base = _realize(client, MMS)
    other = _realize(client, mms, query)
    assert other.status_code == 200 and other.data != base.data
    assert (_cache(app).hits, _cache(app).misses) == (0, 2)


def test_errors_are_not_kept(app):
    client = app.test_client()
    bad = b"maingloss,duration\nNO-SUCH-GLOSS-XYZ,0.4\n"
    for _ in range(2):
        assert _realize(client, bad).status_code == 400
    cache = _cache(app)
    assert (cache.hits, cache.misses, len(cache)) == (0, 2, 0)


def test_a_users_avatar_is_never_kept(app):
    client = app.test_client()
    data, _ = pack(build_humanoid(mesh=True, extension="VRMC_vrm"))
    data.pop("buffers", None)
    rig = json.dumps(data).encode()
    for _ in range(2):
        form = {"file": (io.BytesIO(MMS), "s.mms.csv"),
                "rig": (io.BytesIO(rig), "rig.json", "application/json")}
        resp = client.post("/api/realize?format=glb", data=form, content_type="multipart/form-data")
        assert resp.status_code == 200
    assert "mms_answers" not in app.extensions or len(_cache(app)) == 0


def test_bounded_in_entries_and_bytes_least_recently_used_first():
    cache = AnswerCache(max_entries=3, max_bytes=400)
    made = []

    def make(name, size):
        def run():
            made.append(name)
            return b"x" * size, name
        return run

    for name in "abc":
        cache.get_or_make(name, make(name, 50))
    cache.get_or_make("a", make("a", 50))  # a is now the most recently used
    cache.get_or_make("d", make("d", 50))  # four entries: b (least recently used) goes
    assert made == ["a", "b", "c", "d"]
    cache.get_or_make("b", make("b", 50))
    assert made[-1] == "b" and len(cache) == 3
    cache.get_or_make("big", make("big", 100))  # bytes: 50 * 3 + 100 fits, but four entries do not
    assert len(cache) == 3 and cache._bytes <= 400
    cache.get_or_make("huge", make("huge", 101))  # more than a quarter of the bytes: made, not kept
    cache.get_or_make("huge", make("huge", 101))
    assert made[-2:] == ["huge", "huge"]


def test_an_exception_is_not_kept():
    cache = AnswerCache()

    def fail():
        raise RuntimeError("no")

    for _ in range(2):
        with pytest.raises(RuntimeError):
            cache.get_or_make("k", fail)
    assert len(cache) == 0 and cache.misses == 2
