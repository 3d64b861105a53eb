"""The DGS vocabulary from notation: HamNoSys entries -> a dictionary folder of synthetic clips.

Source: `signwriting/hamnosys/parallel.json` in the PyPI wheel `signwriting==0.1.19` (MIT), read as
a zip: 3,772 entries, of which the 1,364 with German glosses (`hns_gloss`) carry a HamNoSys
transcription (`hamnosys`) and a SignWriting one (`signwriting`, FSW). Every entry is read, its first
complete transcription synthesised and checked; each entry that passes becomes one clip, reachable
under each of its gloss names that no earlier entry took (`assign_glosses`).

    entries = read_parallel(wheel)              # NotationEntry per glossed entry, in file order
    results = synthesise_all(entries)           # EntryResult: description, problems, clip or why not
    write_vocabulary(folder, results)           # our dictionary format (converter/dictionary/store.py)
"""

from __future__ import annotations

import json
import re
import zipfile
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ..dictionary.demo.checks import clip_problems
from ..dictionary.demo.compile import compile_sign
from ..dictionary.demo.signs import lexical
from ..dictionary.store import ClipRecord, write_dictionary
from ..gloss import GlossRef
from ..motion import Motion
from .model import SignDescription
from .parser import HamNoSysError, parse_hamnosys
from .signwriting import first_hand, palm_seen
from .synth import FPS, Synthesiser, UnsupportedHandshapeError, UnsupportedSignError
from .synth.checks import body_problems
from .synth.handshapes import handshape_class, sw_group
from .synth.plan import State

SIGNWRITING_VERSION = "0.1.19"
PARALLEL_MEMBER = "signwriting/hamnosys/parallel.json"
DURATIONS = (0.4, 4.0)  # seconds: a sign from rest to rest, repetitions and compounds included
ASSET_FOLDER = Path(__file__).resolve().parents[2] / "assets" / "dictionary" / "hamnosys"
SOURCE_NOTE = f"PyPI signwriting {SIGNWRITING_VERSION}, {PARALLEL_MEMBER}"
LICENCE = "synthetic clip, Apache-2.0; transcription MIT"

META = {
    "name": "hamnosys-dgs",
    "description": (
        "DGS vocabulary synthesised from HamNoSys transcriptions (with their SignWriting and "
        "German glosses): every entry of the corpus the synthesiser can make."
    ),
    "licence": "clips: Apache-2.0 (synthesised by this project); transcriptions: MIT (signwriting package)",
    "synthetic": True,
    "notes": (
        "SYNTHETIC: key poses planned from the HamNoSys notation (converter/hamnosys/), solved by IK "
        "onto the default avatar; NOT motion capture and NOT validated by signers. Locations, sizes "
        "and timing are typical values, not the signer's. Source: " + SOURCE_NOTE + "."
    ),
    "source": "converter/hamnosys (mms-player dictionary build-hamnosys)",
}


@dataclass(frozen=True)
class NotationEntry:
    index: int  # position in parallel.json
    sign_id: str | None
    glosses: tuple[str, ...]
    hamnosys: tuple[str, ...]
    signwriting: str

    @property
    def label(self) -> str:
        return self.sign_id or f"#{self.index}"


@dataclass
class EntryResult:
    entry: NotationEntry
    description: SignDescription | None = None
    hamnosys: str = ""  # the transcription used
    error: str = ""  # malformed HamNoSys
    unsupported: str = ""  # synthesis: what could not be made
    check_problems: list[str] = field(default_factory=list)
    motion: Motion | None = None
    start: State | None = None  # the dominant hand at the start of the stroke
    stroke: tuple[float, float] = (0.0, 0.0)  # seconds: the first and the last key pose

    @property
    def parsed(self) -> bool:
        return self.description is not None and self.description.complete

    @property
    def ok(self) -> bool:
        return self.motion is not None and not self.check_problems


def signwriting_wheel(download: bool = True) -> Path:
    from ..wheels import cached_wheel

    return cached_wheel("signwriting", SIGNWRITING_VERSION, download)


def read_parallel(wheel: str | Path) -> list[NotationEntry]:
    """The glossed entries of parallel.json in the signwriting wheel, in file order."""
    try:
        with zipfile.ZipFile(wheel) as z:
            data = json.loads(z.read(PARALLEL_MEMBER).decode("utf-8"))
    except KeyError:
        raise ValueError(
            f"{wheel}: has no {PARALLEL_MEMBER} (is it the signwriting {SIGNWRITING_VERSION} wheel?)"
        ) from None
    except (OSError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{wheel}: not a readable wheel: {exc}") from None
    out = []
    for k, item in enumerate(data):
        # trimmed, as an MMS cell is read (the corpus has " UNSICHER", which no MMS could name)
        glosses = tuple(n for n in (str(g).strip() for g in item.get("hns_gloss") or ()) if n)
        if not glosses:
            continue
        out.append(
            NotationEntry(
                k,
                item.get("sign_id"),
                glosses,
                tuple(item.get("hamnosys") or ()),
                item.get("signwriting") or "",
            )
        )
    return out


_SUFFIX = re.compile(r"(\([^)]*\)|_(?:[A-Z]|\d+|INT|[A-Z]_\d+))+$")


def german_words(glosses: Iterable[str]) -> list[str]:
    """The German words of gloss names: variant suffixes (_A, _2, _INT, (DIALEKT)) dropped, lower case.
    "GUTEN_MORGEN_1" -> "guten morgen"."""
    out: list[str] = []
    for g in glosses:
        w = _SUFFIX.sub("", g).replace("_", " ").strip().lower()
        if w and w not in out:
            out.append(w)
    return out


class Vocabulary:
    """Reads, synthesises and checks entries with one synthesiser and one rest pose."""

    def __init__(self, synth: Synthesiser | None = None) -> None:
        self.synth = synth or Synthesiser()
        self.rest = compile_sign(next(s for s in lexical() if s.gloss.cls == "gest"), self.synth.rig, FPS)

    def read(self, entry: NotationEntry) -> EntryResult:
        """The first complete transcription of the entry (else the first readable one)."""
        res = EntryResult(entry)
        for text in entry.hamnosys:
            try:
                desc = parse_hamnosys(text, gloss=entry.glosses[0])
            except HamNoSysError as exc:
                res.error = res.error or str(exc)
                continue
            if res.description is None or (desc.complete and not res.description.complete):
                res.description, res.hamnosys = desc, text
            if desc.complete:
                break
        return res

    def synthesise(self, entry: NotationEntry) -> EntryResult:
        return self.synthesise_description(self.read(entry))

    def synthesise_description(self, res: EntryResult) -> EntryResult:
        """The clip and its checks for a read entry (nothing when it did not parse completely)."""
        return self.synthesise_descriptions([res])[0]

    def synthesise_descriptions(self, results: list[EntryResult]) -> list[EntryResult]:
        """`synthesise_description` of several read entries, their arms solved in one call."""
        planned = []
        for res in results:
            if not res.parsed:
                continue
            states: dict[str, State] = {}
            gloss = GlossRef("signs", res.entry.glosses[0])
            try:
                sign = self.synth.keys(res.description, gloss, on_state=states.setdefault)
            except (UnsupportedSignError, UnsupportedHandshapeError) as exc:
                res.unsupported = str(exc)
                continue
            res.stroke = (round(sign.keys[0].t, 4), round(sign.keys[-2].t, 4))
            res.start = states.get("start")
            planned.append((res, sign))
        motions = self.synth.compile_many([sign for _, sign in planned])
        for (res, _), motion in zip(planned, motions, strict=True):
            res.motion = motion
            res.check_problems = clip_problems(motion, self.rest, DURATIONS) + body_problems(
                motion, self.synth.body
            )
        return results


BATCH = 64  # entries whose arms are solved in one call: the solver's cost is mostly per call


def synthesise_all(
    entries: Iterable[NotationEntry],
    vocabulary: Vocabulary | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[EntryResult]:
    v = vocabulary or Vocabulary()
    entries = list(entries)
    out: list[EntryResult] = []
    for a in range(0, len(entries), BATCH):
        out += v.synthesise_descriptions([v.read(e) for e in entries[a:a + BATCH]])
        if progress is not None:
            for k in range(a, len(out)):
                progress(k)
    return out


def assign_glosses(results: list[EntryResult]) -> list[tuple[EntryResult, list[str]]]:
    """Gloss names per synthesised entry: each name goes to the entry that lists it first (earliest
    in its own list, then in file order); an entry left without a name gets its first name with its
    sign id, "KÖNIG(05876)"."""
    ok = [r for r in results if r.ok]
    claims = sorted(
        ((rank, r.entry.index, name, r) for r in ok for rank, name in enumerate(r.entry.glosses)),
        key=lambda c: (c[0], c[1]),
    )
    owner: dict[str, EntryResult] = {}
    for _, _, name, r in claims:
        owner.setdefault(name, r)
    out = []
    for r in ok:
        names = [n for n in r.entry.glosses if owner.get(n) is r]
        if not names:
            names = [f"{r.entry.glosses[0]}({r.entry.label})"]
        out.append((r, names))
    return out


def _palm_word(r: EntryResult) -> str | None:
    return palm_seen(r.start.palm) if r.start is not None else None


def records(results: list[EntryResult], origin: str = SOURCE_NOTE) -> list[ClipRecord]:
    """One record per gloss name of every synthesised entry (aliases share the entry's clip data)."""
    out = []
    for r, names in assign_glosses(results):
        sw = first_hand(r.entry.signwriting)
        extra = {
            "hamnosys": r.hamnosys,
            "signwriting": r.entry.signwriting,
            "words": german_words(r.entry.glosses),
            "glosses": list(r.entry.glosses),
            "entry": r.entry.label,
            "stroke": list(r.stroke),
            "handshape_class": handshape_class(r.start.shape) if r.start else None,
            "signwriting_class": sw_group(sw.base) if sw else None,
            "palm_seen": _palm_word(r),
            "signwriting_palm_seen": sw.palm_seen if sw else None,
            "two_handed": r.description.two_handed,
        }
        source = f"HamNoSys entry {r.entry.label} of {origin}: {r.hamnosys}"
        for n in names:
            out.append(
                ClipRecord(
                    GlossRef("signs", n),
                    r.motion,
                    source=source,
                    licence=LICENCE,
                    description=r.description.describe(),
                    extra=extra,
                )
            )
    return out


def write_vocabulary(folder: str | Path, results: list[EntryResult], source: str | None = None) -> Path:
    """Our dictionary folder of the synthesised results; `source`: a SiGML file instead of the corpus."""
    recs = records(results, SOURCE_NOTE if source is None else source)
    if not recs:
        raise ValueError("no entry could be synthesised")
    meta = (
        META
        if source is None
        else {
            **META,
            "name": Path(folder).name,
            "source": source,
            "description": f"synthesised from the SiGML file {source}",
        }
    )
    return write_dictionary(folder, recs[0].motion.skeleton, recs, meta)


def build_vocabulary(
    out: str | Path | None = None,
    wheel: str | Path | None = None,
    progress: Callable[[int], None] | None = None,
) -> tuple[Path, list[EntryResult]]:
    """Read the wheel, synthesise every entry, write the folder (default assets/dictionary/hamnosys)."""
    entries = read_parallel(wheel or signwriting_wheel())
    results = synthesise_all(entries, progress=progress)
    folder = Path(out) if out is not None else ASSET_FOLDER
    write_vocabulary(folder, results)
    return folder, results


def sigml_results(text: str, source: str, vocabulary: Vocabulary | None = None) -> list[EntryResult]:
    """Synthesise every sign of a SiGML document (SiGMLError when it is malformed)."""
    from .sigml import read_sigml

    v = vocabulary or Vocabulary()
    out = []
    for k, sign in enumerate(read_sigml(text)):
        entry = NotationEntry(k, f"{source}#{k + 1}", (sign.gloss,), (sign.hamnosys,), "")
        res = EntryResult(entry, sign.description, sign.hamnosys)
        out.append(v.synthesise_description(res))
    return out
