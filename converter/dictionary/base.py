"""The in-memory dictionary every backend (demo index, BVH folder, ...) produces."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

from ..gloss import GlossMatcher, GlossRef, Nominal
from ..motion import Motion
from ..skeleton import Skeleton


class Source(str):
    """Where a clip comes from: a file (path inside its package, or on disk), the package that ships
    it and its version; `text` is a free description (what older indexes held as `source`).

    It is also the readable one-line text (a str), so code that treats a source as text keeps working."""

    file: str
    package: str
    version: str
    text: str

    def __new__(cls, file: str = "", package: str = "", version: str = "", text: str = "") -> Source:
        where = " ".join(x for x in (package, version) if x)
        readable = text or (f"{file} ({where})" if where and file else file or where)
        obj = super().__new__(cls, readable)
        obj.file, obj.package, obj.version, obj.text = file, package, version, text
        return obj

    @classmethod
    def of(cls, value: object) -> Source:
        """A Source from a Source, a plain string (-> text) or a mapping with the four fields."""
        if isinstance(value, Source):
            return value
        if isinstance(value, Mapping):
            return cls(**{k: str(value.get(k) or "") for k in ("file", "package", "version", "text")})
        return cls(text=str(value or ""))

    def to_dict(self) -> dict[str, str]:
        return {"file": self.file, "package": self.package, "version": self.version, "text": str(self)}

    def __repr__(self) -> str:
        return (f"Source(file={self.file!r}, package={self.package!r}, version={self.version!r}, "
                f"text={self.text!r})")

    def __reduce__(self):  # pickling (the server's worker processes) keeps the fields
        return (Source, (self.file, self.package, self.version, self.text))


@dataclass(frozen=True)
class Entry:
    gloss: GlossRef
    frames: int
    fps: float
    source: Source | str = ""
    licence: str = ""
    extra: Mapping[str, object] = field(default_factory=dict)
    recorded: bool = False  # recorded from a signer (True) or authored / synthesised (False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "source", Source.of(self.source))

    def provenance(self) -> dict[str, object]:
        """The entry's `source` (file, package, version, text), `licence` and `recorded`, for JSON."""
        return {"source": self.source.to_dict(), "licence": self.licence, "recorded": self.recorded,
                **({"dictionary": self.extra["dictionary"]} if "dictionary" in self.extra else {})}

    @property
    def duration(self) -> float:
        return (self.frames - 1) / self.fps

    @property
    def nominal(self) -> Nominal:
        return Nominal(self.frames, self.fps)


class Dictionary:
    """Glosses -> clips. Look-ups go through the index only: gloss text never becomes a path."""

    def __init__(
        self,
        skeleton: Skeleton,
        entries: Iterable[Entry],
        load_clip: Callable[[Entry], Motion],
        name: str = "dictionary",
        meta: Mapping[str, object] | None = None,
    ) -> None:
        self.skeleton = skeleton
        self.name = name
        self.meta = dict(meta or {})
        self._entries: dict[GlossRef, Entry] = {e.gloss: e for e in entries}
        self._load_clip = load_clip
        self._clips: dict[GlossRef, Motion] = {}
        self._matcher: GlossMatcher | None = None

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, gloss: object) -> bool:
        return gloss in self._entries

    def entries(self) -> list[Entry]:
        return sorted(self._entries.values(), key=lambda e: (e.gloss.cls, e.gloss.name))

    def entry(self, gloss: GlossRef) -> Entry | None:
        return self._entries.get(gloss)

    def glosses(self) -> list[GlossRef]:
        return [e.gloss for e in self.entries()]

    def nominal(self, gloss: GlossRef) -> Nominal | None:
        e = self._entries.get(gloss)
        return e.nominal if e else None

    def clip(self, gloss: GlossRef) -> Motion:
        """The recorded clip (frame 0 = sign start); KeyError when unknown."""
        if gloss not in self._clips:
            self._clips[gloss] = self._load_clip(self._entries[gloss])
        return self._clips[gloss]

    def gloss_matcher(self) -> GlossMatcher:
        """The 'did you mean' index of this dictionary's glosses (built once: the entries never change)."""
        if self._matcher is None:
            self._matcher = GlossMatcher(self.glosses())
        return self._matcher

    def nearest(self, gloss: GlossRef, n: int = 3) -> list[GlossRef]:
        """Closest known glosses by spelling, same class first (for 'did you mean')."""
        return self.gloss_matcher().closest(gloss, n)
