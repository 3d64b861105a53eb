"""Video arithmetic and subtitles, without a browser: sizes, frame counts, WebVTT."""

from __future__ import annotations

import pytest

from server.video.spec import frame_count, output_size
from server.video.vtt import webvtt


@pytest.mark.parametrize("res, pct, size", [((1080, 1920), 100, (1080, 1920)), ((1080, 1920), 50, (540, 960)),
                                            ((1080, 1920), 25, (270, 480)), ((1081, 1919), 100, (1080, 1920)),
                                            ((333, 333), 10, (34, 34)), ((16, 16), 1, (2, 2))])
def test_output_size_scales_and_keeps_sizes_even(res, pct, size):
    assert output_size(*res, pct) == size


@pytest.mark.parametrize("duration, fps, frames", [(2.0, 10, 20), (2.05, 10, 21), (0.0, 60, 1),
                                                   (1 / 60, 60, 1), (5.8, 10, 58), (3.4999999, 10, 35)])
def test_frame_count_covers_the_duration_to_within_a_frame(duration, fps, frames):
    n = frame_count(duration, fps)
    assert n == frames
    assert abs(n / fps - duration) <= 1 / fps + 1e-9


def test_webvtt_cues_skip_holds_and_empty_rows():
    text = webvtt([
        {"row": 1, "gloss": "INDEX", "start": 0.2, "end": 0.7},
        {"row": 2, "gloss": "<HOLD>", "start": 0.7, "end": 1.0, "hold": True},
        {"row": 3, "gloss": "num:1-5", "start": 3661.25, "end": 3662.0, "part_of": None},
        {"row": 4, "gloss": "", "start": 4, "end": 5},
        {"row": 5, "gloss": "A --> B\nC", "start": 5, "end": 5},
    ])
    # issue 15: captions show the gloss as the user reads it, without the dictionary class (num:)
    assert text.splitlines() == ["WEBVTT", "", "1", "00:00:00.200 --> 00:00:00.700", "INDEX", "",
                                 "2", "01:01:01.250 --> 01:01:02.000", "1-5"]


def test_webvtt_text_cannot_break_the_cue_syntax():
    text = webvtt([{"gloss": "A --> B\nC", "start": 0, "end": 1}])
    assert text.count("-->") == 1 and "A -> B C" in text
