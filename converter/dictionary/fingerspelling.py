"""The recorded finger alphabets of the PyPI wheel `spoken-to-signed` 0.4.0 (MIT), as dictionaries.

The wheel ships `spoken_to_signed/assets/fingerspelling_lexicon/<language>/*.pose` (MediaPipe
Holistic landmarks of human signers, 19 sign languages) with `index.csv` (path, spoken_language,
signed_language, start, end, words, glosses, priority). It is read as a zip, fetched once with
`pip download --no-deps` into the cache (as the avatar's wheel is) and never installed: the player
does not depend on it. `build_fingerspelling("gsg")` writes assets/dictionary/fingerspelling-gsg/.
"""

from __future__ import annotations

import csv
import io
import zipfile
from pathlib import Path

from ..gloss import GlossRef
from ..pose.format import parse_pose
from ..pose.importer import PoseItem, import_items
from ..pose.solve import SolveOptions
from ..skeleton import Skeleton
from ..wheels import cached_wheel
from .base import Source
from .load import ASSETS, DEMO_DICTIONARY
from .store import DictionaryError

PACKAGE, VERSION = "spoken-to-signed", "0.4.0"
WHEEL_NAME = f"spoken_to_signed-{VERSION}-py3-none-any.whl"
LEXICON = "spoken_to_signed/assets/fingerspelling_lexicon/"
LICENCE = f"MIT ({PACKAGE} {VERSION}, Copyright (c) 2026 ZurichNLP)"
# Letters as the upstream dictionary names them (fa:AUM for Ä, ...).
_LETTER_NAMES = {"Ä": "AUM", "Ö": "OUM", "Ü": "UUM", "ß": "SS", "ẞ": "SS"}


def wheel_path(download: bool = True) -> Path:
    """The cached wheel, fetched with pip when missing and `download` is true."""
    return cached_wheel(PACKAGE, VERSION, download)


def letter_gloss(text: str) -> GlossRef:
    """The finger-alphabet gloss of a lexicon letter: `fa:A`, `fa:AUM` for ä, `fa:SS` for ß."""
    t = text.strip()
    name = _LETTER_NAMES.get(t) or _LETTER_NAMES.get(t.upper()) or t.upper()
    return GlossRef("fa", name)


def lexicon_rows(wheel: zipfile.ZipFile, language: str) -> list[dict[str, str]]:
    """The index rows of one signed language, lowest priority value first per letter."""
    try:
        text = wheel.read(LEXICON + "index.csv").decode("utf-8")
    except KeyError:
        raise DictionaryError(f"{wheel.filename}: no {LEXICON}index.csv "
                              f"(not {PACKAGE} {VERSION}?)") from None
    rows = [r for r in csv.DictReader(io.StringIO(text)) if r["signed_language"] == language]
    if not rows:
        langs = sorted({r["signed_language"] for r in csv.DictReader(io.StringIO(text))})
        raise DictionaryError(f"no fingerspelling lexicon for {language!r}; the wheel has {', '.join(langs)}")
    best: dict[GlossRef, dict[str, str]] = {}
    for r in sorted(rows, key=lambda r: (float(r.get("priority") or 0), r["path"])):
        best.setdefault(letter_gloss(r["glosses"]), r)
    return list(best.values())


def build_fingerspelling(language: str = "gsg", out: str | Path | None = None,
                         wheel: str | Path | None = None, skeleton_path: str | Path | None = None,
                         fps: float = 60.0) -> Path:
    """Solve one language's recorded letters onto the avatar and write the dictionary folder."""
    from ..avatar import load_avatar_skeleton
    from .load import load_dictionary

    folder = Path(out) if out is not None else ASSETS / f"fingerspelling-{language}"
    path = Path(wheel) if wheel is not None else wheel_path()
    skeleton = Skeleton.load(skeleton_path) if skeleton_path else load_avatar_skeleton()
    try:
        zf = zipfile.ZipFile(path)
    except (OSError, zipfile.BadZipFile) as exc:
        raise DictionaryError(f"{path}: not a readable wheel: {exc}") from None
    with zf:
        items = []
        for r in lexicon_rows(zf, language):
            member = LEXICON + r["path"]
            try:
                data = zf.read(member)
            except KeyError:
                raise DictionaryError(f"{path}: index names {member}, which the wheel lacks") from None
            items.append(PoseItem(
                pose=parse_pose(data, f"{path.name}!{member}"), gloss=letter_gloss(r["glosses"]),
                source=Source(file=member, package=PACKAGE, version=VERSION), licence=LICENCE,
                extra={"letter": r["glosses"], "language": language, "spoken_language": r["spoken_language"]},
            ))
    # Joints the recordings do not drive (the other arm) rest as the demo's rest pose does.
    rest = load_dictionary(DEMO_DICTIONARY).clip(GlossRef("gest", "PAUSENPOSITION")).rotations[0]
    meta = {
        "name": f"fingerspelling-{language}",
        "description": f"Finger alphabet of sign language {language!r}, recorded from human signers "
                       f"(MediaPipe Holistic landmarks), solved onto the default avatar.",
        "licence": LICENCE,
        "source": f"PyPI wheel {PACKAGE}=={VERSION}, {LEXICON}{language}/ (read as a zip)",
        "notes": "RECORDED: the clips follow human signers' landmarks (2D: depth recovered by fitting "
                 "the avatar's hand and arm, see docs/dictionary.md). Built by `mms-player dictionary "
                 f"build-fingerspelling --language {language}`.",
    }
    # Some lexicons were recorded left-handed (ise): each file signs with the hand it tracks most.
    import_items(items, folder, skeleton, meta, SolveOptions(fps=fps, signer_hand="auto"), base=rest)
    return folder
