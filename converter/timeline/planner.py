"""Plan an MMS: where each row plays on the output timeline (seconds), how fast, with what.

Timing is exact in seconds (no frame rounding): the realiser samples at any rate. Where this
differs from upstream's frame arithmetic, docs/mms-format.md says why (within one frame at 60 fps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..gloss import DEFAULT_CLASS, GlossMatcher, GlossRef, Lexicon
from ..mms.collect import Collector
from ..mms.columns import MAX_TIMELINE_SECONDS, MIN_ROW_SECONDS, MODES
from ..mms.diagnostics import error, errors_of, warning, warnings_of
from ..mms.table import MmsRow, MmsTable, is_hold
from .plan import ArmOverride, Plan, PlannedRow
from .result import DEFAULT_TRANSITION, PART_FILL, PlanOptions, PlanResult, plan_rows_dict
from .spelling import spell

__all__ = ["DEFAULT_TRANSITION", "MODES", "PART_FILL", "PlanOptions", "PlanResult", "plan_mms",
           "plan_rows_dict"]


# "Did you mean" compares the text with every gloss of the dictionary (tens of ms each on a large one):
# only this many distinct unknown texts get one; the others get the general hint.
MAX_SUGGESTIONS = 20
_SPELLING = "check the spelling and the class prefix (fa:, num:, ...)"


@dataclass
class _Resolved:
    parts: list[GlossRef]  # one for a plain gloss, several for a compound, none for a hold
    nominals: list[float | None]  # seconds per part
    spelled: bool = False  # the fingerspelling fallback for an unknown gloss

    @property
    def nominal(self) -> float | None:
        """The row's recorded length: a compound's parts fill PART_FILL of their slots at 100 %."""
        if not self.nominals or any(n is None for n in self.nominals):
            return None
        total = float(sum(self.nominals))  # type: ignore[arg-type]
        return total if len(self.nominals) == 1 else total / PART_FILL


class _Planner:
    def __init__(self, table: MmsTable, lexicon: Lexicon | None, options: PlanOptions) -> None:
        self.table = table
        self.rows = table.rows
        self.lexicon = lexicon
        self.opt = options
        self.out = Collector()  # capped like the reader's: the table's findings first, then the plan's
        self.out.absorb(table.diagnostics)
        self._near: dict[str, str] = {}  # "did you mean" per unknown text
        self._cache: dict[str, _Resolved | None] = {}
        self._matcher: GlossMatcher | None = None  # built on the first unknown gloss
        self.frame = 1.0 / options.fps

    # -- diagnostics -------------------------------------------------------------------------
    def err(self, r: MmsRow | None, column: str | None, code: str, message: str, value: str | None,
            hint: str) -> None:
        self.out.add(error(code, message, row=r.row if r else None, line=r.line if r else None,
                           column=column, value=value, hint=hint))

    def warn(self, r: MmsRow, column: str | None, code: str, message: str, value: str | None,
             hint: str) -> None:
        self.out.add(warning(code, message, row=r.row, line=r.line, column=column, value=value,
                             hint=hint))

    # -- glosses -----------------------------------------------------------------------------
    def resolve(self, r: MmsRow, text: str, column: str, compounds: bool = True) -> _Resolved | None:
        key = f"{column}\0{text}" if not compounds else text
        if key not in self._cache:
            self._cache[key] = self._resolve(text, compounds)
        res = self._cache[key]
        # every occurrence reports, cached or not
        if res is None:
            if text.strip():  # an empty gloss is the reader's error (empty-gloss), reported once
                self._unknown(r, text, column)
        elif res.spelled:
            self._spelled(r, text, column, res)
        return res

    def _spelled(self, r: MmsRow, text: str, column: str, res: _Resolved) -> None:
        if not self.out.wants(False):
            self.out.drop(False)
            return
        self.warn(r, column, "fingerspelled", f"the dictionary has no gloss {text!r}: it is fingerspelled "
                  f"({' '.join(str(x) for x in res.parts)})", text,
                  "add the sign to the dictionary, or write the letters as a compound (fa:A-B)")

    def _resolve(self, text: str, compounds: bool) -> _Resolved | None:
        g = GlossRef.parse(text)
        if self.lexicon is None:
            return _Resolved([g], [None])
        nominal = self.lexicon.nominal(g)
        if nominal is not None:
            return _Resolved([g], [nominal.duration])
        if compounds and g.cls != DEFAULT_CLASS and "-" in g.name:
            parts = [GlossRef(g.cls, p.strip()) for p in g.name.split("-")]
            noms = [self.lexicon.nominal(p) if p.name else None for p in parts]
            if all(n is not None for n in noms):
                return _Resolved(parts, [n.duration for n in noms])  # type: ignore[union-attr]
        if compounds and self.opt.unknown == "fingerspell":
            letters = spell(g.name, self.lexicon)
            if letters:
                noms = [self.lexicon.nominal(x) for x in letters]
                return _Resolved(letters, [n.duration for n in noms if n is not None], spelled=True)
        return None

    def _unknown(self, r: MmsRow, text: str, column: str) -> None:
        assert self.lexicon is not None
        if not self.out.wants(True):  # capped: no "did you mean" search for a finding not shown
            self.out.drop(True)
            return
        g = GlossRef.parse(text)
        missing = ""
        if g.cls != DEFAULT_CLASS and "-" in g.name:
            lacking = [p for p in g.name.split("-") if not p.strip() or
                       self.lexicon.nominal(GlossRef(g.cls, p.strip())) is None]
            missing = f"; as a compound, its parts {', '.join(repr(p) for p in lacking)} are unknown too"
        if text not in self._near and len(self._near) < MAX_SUGGESTIONS:
            if self._matcher is None:  # a dictionary keeps its own; another lexicon gets one per plan
                own = getattr(self.lexicon, "gloss_matcher", None)
                self._matcher = own() if callable(own) else GlossMatcher(self.lexicon.glosses())
            near = self._matcher.closest(g)
            self._near[text] = f"did you mean {', '.join(str(x) for x in near)}?" if near else _SPELLING
        hint = self._near.get(text, _SPELLING)
        self.err(r, column, "unknown-gloss", f"the dictionary has no gloss {str(g)!r}{missing}", text, hint)

    # -- timing ------------------------------------------------------------------------------
    def mode(self) -> str | None:
        if self.opt.unknown not in ("error", "fingerspell"):
            self.err(None, None, "bad-option", f"unknown fallback {self.opt.unknown!r} for unknown glosses",
                     self.opt.unknown, "use error or fingerspell")
            return None
        if self.opt.mode not in MODES:
            self.err(None, None, "bad-option", f"unknown timing mode {self.opt.mode!r}", self.opt.mode,
                     "use auto, relative or absolute")
            return None
        if self.opt.mode != "auto":
            return self.opt.mode
        rel = any(r.duration not in (None, 0.0) for r in self.rows)
        absolute = [r for r in self.rows if (r.framestart or 0.0) != 0.0 or (r.frameend or 0.0) != 0.0]
        if absolute and not rel:
            return "absolute"
        if absolute and rel:
            return self._relative_if_consistent(absolute)
        return "relative"

    def _relative_if_consistent(self, absolute: list[MmsRow]) -> str | None:
        """Both timings are filled: fine when framestart/frameend agree with the relative timeline."""
        trial = _Planner(self.table, self.lexicon, self.opt)
        spans = trial.relative_spans()
        if spans is None:
            return "relative"  # its own errors will say what is wrong with the relative timing
        starts, ends = spans
        tol = self.frame + 1e-9
        for r in absolute:
            i = r.row - 1
            fs, fe = r.framestart or 0.0, r.frameend or 0.0
            if abs(fs - starts[i]) > tol or abs(fe - ends[i]) > tol:
                self.err(r, "framestart", "mode-conflict",
                         f"the file fills both framestart/frameend and duration/transition, and they "
                         f"disagree: framestart..frameend = {fs:g}..{fe:g} s, duration/transition place "
                         f"the row at {starts[i]:.3f}..{ends[i]:.3f} s", f"{fs:g}..{fe:g}",
                         "choose the timing (--relative or --absolute), or empty the other columns")
                return None
        return "relative"

    def row_nominals(self, resolved: list[_Resolved | None]) -> list[float | None]:
        """Each row's recorded length; a hold's is its arm override's, else the previous row's."""
        noms: list[float | None] = []
        last: float | None = None
        for r, res in zip(self.rows, resolved, strict=True):
            if r.hold:
                arm = self._arm_nominal(r)
                noms.append(arm if arm is not None else last)
            else:
                noms.append(res.nominal if res else None)
                last = noms[-1]
        return noms

    def _arm_nominal(self, r: MmsRow) -> float | None:
        for text in (r.domarm, r.ndomarm):
            if text and not is_hold(text) and self.lexicon is not None:
                n = self.lexicon.nominal(GlossRef.parse(text))
                if n is not None:
                    return n.duration
        return None

    def _length(self, r: MmsRow, nominal: float | None, column: str) -> float | None:
        """Seconds a row lasts when its length comes from `duration` (or the recording)."""
        ignore = self.opt.ignore_gloss_duration and not r.hold
        if r.duration is None or r.duration_pct or ignore:
            frac = 1.0 if (r.duration is None or ignore) else r.duration
            if nominal is None:
                if self.lexicon is None:
                    self.err(r, column, "needs-nominal", "this duration is relative to the recorded length "
                             "of the sign, and no dictionary was given", r.duration_text or "",
                             "give a dictionary (--dictionary), or write the duration in seconds")
                elif r.hold:
                    self.err(r, column, "needs-nominal", "a <HOLD> with a percentage needs a previous sign "
                             "or an arm gloss to measure it against", r.duration_text or "",
                             "write the hold's duration in seconds")
                return None  # unknown gloss: already reported
            return frac * nominal
        return r.duration

    def relative_spans(self, noms: list[float | None] | None = None) -> tuple[np.ndarray, np.ndarray] | None:
        if noms is None:
            noms = self.row_nominals([self.resolve(r, r.maingloss, "maingloss") if not r.hold else None
                                      for r in self.rows])
        n = len(self.rows)
        d = np.zeros(n)
        t = np.zeros(n)
        ok = True
        for i, r in enumerate(self.rows):
            length = self._length(r, noms[i], "duration")
            if length is None:
                ok = False
            elif length <= 0:
                self.err(r, "duration", "zero-duration", "the row lasts 0 s in relative timing",
                         r.duration_text or "", "give a positive duration (seconds or N%)")
                ok = False
            elif length < MIN_ROW_SECONDS:
                self._too_short(r, "duration", length, r.duration_text or "")
                ok = False
            else:
                d[i] = length
            t[i] = DEFAULT_TRANSITION if r.transition is None else r.transition
        if not ok:
            return None
        ends = np.cumsum(t + d)  # start_i = end_{i-1} + transition_i; end_i = start_i + duration_i
        return ends - d, ends

    def absolute_spans(self, noms: list[float | None]) -> tuple[np.ndarray, np.ndarray] | None:
        n = len(self.rows)
        s = np.zeros(n)
        e = np.zeros(n)
        ok = True
        for i, r in enumerate(self.rows):
            if r.framestart is None:
                self.err(r, "framestart", "missing-time", "absolute timing needs framestart (seconds)", "",
                         "fill framestart and frameend, or use relative timing (duration/transition)")
                ok = False
                continue
            s[i] = r.framestart
            if self.opt.ignore_gloss_duration and not r.hold:
                length = self._length(r, noms[i], "frameend")
                if length is None:
                    ok = False
                    continue
                e[i] = s[i] + length
            elif r.frameend is None:
                self.err(r, "frameend", "missing-time", "absolute timing needs frameend (seconds)", "",
                         "fill framestart and frameend, or use relative timing (duration/transition)")
                ok = False
                continue
            else:
                e[i] = r.frameend
            if e[i] <= s[i]:
                same = e[i] == s[i]
                self.err(r, "frameend", "zero-length" if same else "end-before-start",
                         f"frameend ({e[i]:g} s) {'equals' if same else 'is before'} framestart "
                         f"({s[i]:g} s): the row would last " + ("0 s" if same else "less than nothing"),
                         f"{r.frameend:g}" if r.frameend is not None else "",
                         "frameend must be later than framestart (both in seconds)")
                ok = False
            elif e[i] - s[i] < MIN_ROW_SECONDS:
                value = f"{r.frameend:g}" if r.frameend is not None else ""
                self._too_short(r, "frameend", e[i] - s[i], value)
                ok = False
        return (s, e) if ok else None

    def _too_short(self, r: MmsRow, column: str, length: float, value: str) -> None:
        self.err(r, column, "too-short", f"the row lasts {length:.3g} s, less than the shortest row "
                 f"({MIN_ROW_SECONDS:g} s)", value, f"give the row at least {MIN_ROW_SECONDS:g} s "
                 "(durations are in seconds: 0.5 is half a second)")

    # -- the plan ----------------------------------------------------------------------------
    def run(self) -> PlanResult:
        if not self.rows:
            return self._result(None, None)
        mode = self.mode()
        resolved = [None if r.hold else self.resolve(r, r.maingloss, "maingloss") for r in self.rows]
        arms = [self._arms(r) for r in self.rows]
        if self.out.has_error or mode is None:
            return self._result(None, mode)
        noms = self.row_nominals(resolved)
        spans = self.relative_spans(noms) if mode == "relative" else self.absolute_spans(noms)
        if spans is None:
            return self._result(None, mode)
        starts, ends = spans
        order = np.argsort(starts, kind="stable") if mode == "absolute" else np.arange(len(self.rows))
        if mode == "absolute" and not self._check_order(order, starts, ends):
            return self._result(None, mode)
        planned: list[PlannedRow] = []
        prev_end = 0.0
        for i in order.tolist():
            r = self.rows[i]
            s, e = float(starts[i]), float(ends[i])
            planned += self._plan_row(r, resolved[i], noms[i], arms[i], s, e, s - prev_end, mode)
            prev_end = e
        duration = float(ends.max())
        if duration > MAX_TIMELINE_SECONDS:
            last = self.rows[int(np.argmax(ends))]
            self.err(last, None, "too-long", f"the MMS lasts {duration:g} s, more than the "
                     f"{MAX_TIMELINE_SECONDS:g} s allowed", None, "split it into shorter MMS")
            return self._result(None, mode)
        return self._result(Plan(tuple(planned), duration, self.opt.fps, mode), mode)

    def _check_order(self, order: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> bool:
        ok = True
        back = np.flatnonzero(np.diff(starts) < 0)  # in file order: a row starting before its predecessor
        if len(back):
            early = self.rows[int(back[0]) + 1]
            self.warn(early, "framestart", "order", f"the row starts before row {early.row - 1}; rows play "
                      "in framestart order", f"{early.framestart:g}", "sort the rows by framestart")
        first = self.rows[int(order[0])]
        if first.hold and not self.rows[0].hold:
            self.err(first, "maingloss", "hold-first", "<HOLD> is the first row in time: there is no "
                     "previous pose to hold", first.maingloss, "start with a sign")
            ok = False
        for side in ("domarm", "ndomarm"):
            if first is not self.rows[0] and is_hold(getattr(first, side)):
                self.err(first, side, "hold-first", f"<HOLD> in {side} on the first row in time: the arm "
                         "has no previous pose", getattr(first, side), f"leave {side} empty in that row")
                ok = False
        for a, b in zip(order[:-1].tolist(), order[1:].tolist(), strict=True):
            if starts[b] < ends[a] - 1e-9:
                rb, ra = self.rows[b], self.rows[a]
                self.err(rb, "framestart", "overlap", f"the row starts at {starts[b]:g} s, before row "
                         f"{ra.row} ends ({ends[a]:g} s)", f"{rb.framestart:g}",
                         f"start it at {ends[a]:g} s or later (rows in absolute timing must not overlap)")
                ok = False
        return ok

    def _arms(self, r: MmsRow) -> list[tuple[str, str, _Resolved | None, bool]]:
        out = []
        for side, text in (("dom", r.domarm), ("ndom", r.ndomarm)):
            if not text:
                continue
            if is_hold(text):
                out.append((side, text, None, True))
            else:
                out.append((side, text, self.resolve(r, text, side + "arm", compounds=False), False))
        return out

    def _plan_row(self, r: MmsRow, res: _Resolved | None, nominal: float | None,
                  arms: list[tuple[str, str, _Resolved | None, bool]], s: float, e: float, gap: float,
                  mode: str) -> list[PlannedRow]:
        d = e - s
        infl = {} if self.opt.without_inflection else dict(r.inflections)
        timing_col = "duration" if mode == "relative" else "frameend"
        overrides = []
        for side, text, ares, hold in arms:
            anom = ares.nominals[0] if ares else None
            speed = anom / d if anom else (0.0 if hold else float("nan"))
            if speed > self.opt.max_speed:
                self._too_fast(r, f"{side}arm", text, speed, anom, d)
            overrides.append(ArmOverride(side, ares.parts[0] if ares else None, hold, text, s, e, speed))
        arms_t = tuple(overrides)
        common = dict(row=r.row, text=r.maingloss, line=r.line, inflections=infl, nonmanuals=r.nonmanuals)
        if r.hold or res is None:
            return [PlannedRow(gloss=None, start=s, end=e, speed=0.0, hold=True, transition=gap, arms=arms_t,
                               **common)]
        if len(res.parts) == 1:
            n0 = res.nominals[0]
            speed = (n0 / d if n0 > 0 else 1.0) if n0 is not None else float("nan")
            if speed > self.opt.max_speed:
                self._too_fast(r, timing_col, r.maingloss, speed, n0, d)
            return [PlannedRow(gloss=res.parts[0], start=s, end=e, speed=speed, transition=gap, arms=arms_t,
                               nominal=n0, **common)]
        # Compound: slots proportional to the parts' recordings, each part plays PART_FILL of its slot.
        noms = np.array([n or 0.0 for n in res.nominals])
        weights = noms / noms.sum() if noms.sum() > 0 else np.full(len(noms), 1.0 / len(noms))
        bounds = s + d * np.concatenate([[0.0], np.cumsum(weights)])
        parts = []
        for k, g in enumerate(res.parts):
            ps = float(bounds[k])
            pe = ps + PART_FILL * float(bounds[k + 1] - bounds[k])
            n0 = float(noms[k])
            speed = n0 / (pe - ps) if n0 > 0 and pe > ps else 1.0
            if speed > self.opt.max_speed:
                self._too_fast(r, timing_col, str(g), speed, n0, pe - ps)
            tr = gap if k == 0 else ps - parts[-1].end
            parts.append(PlannedRow(gloss=g, start=ps, end=pe, speed=speed, part=k, parts=len(res.parts),
                                    transition=tr, arms=arms_t if k == 0 else (), nominal=n0, span=(s, e),
                                    **common))
        return parts

    def _too_fast(self, r: MmsRow, column: str, what: str, speed: float, rec: float | None,
                  played: float) -> None:
        self.warn(r, column, "too-fast", f"{what} plays {speed:.1f}x faster than recorded ({rec:.3g} s in "
                  f"{played:.3g} s)", r.duration_text if column == "duration" else None,
                  f"signs faster than {self.opt.max_speed:g}x rarely look human; give the row more time")

    def _result(self, plan: Plan | None, mode: str | None) -> PlanResult:
        allx = list(self.out.result())
        errs = errors_of(allx)
        return PlanResult(None if errs else plan, errs, warnings_of(allx), mode)


def plan_mms(table: MmsTable, lexicon: Lexicon | None = None,
             options: PlanOptions | None = None) -> PlanResult:
    """Plan a read MMS. `lexicon` gives nominal lengths (None: seconds-only files, glosses unchecked).

    Never raises on bad input: the reader's diagnostics and the planner's come back in the result;
    `.plan` is None whenever there is an error.
    """
    return _Planner(table, lexicon, options or PlanOptions()).run()
