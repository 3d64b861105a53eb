// Timeline under the view: one block per row (gloss; holds marked), transitions between, a ruler,
// the playhead; click or drag to seek, click a block to select its row. When a row gives an arm its own
// gloss (domarm / ndomarm), the lane splits into a lane per arm showing what each arm signs (INDEX
// during a <HOLD> row, hold where an arm holds). Below, the non-manual lane: one line per channel, a
// block per span with its onset and offset; click one to select its rows. The track is a slider
// (aria-valuenow = the playhead; the editor's keys move it) and can be marked stale.
import { isMainRow } from '../player/index.js';
import { el, formatTime } from './dom.js';
import { CHANNEL_COLOURS } from './nonmanuals.js';

const NM_LINE = 14; // px per non-manual channel

export class Timeline extends EventTarget {
  constructor(container) {
    super();
    this.duration = 0;
    this.rows = [];
    this.blocks = []; // [{row, el}] of the lane, kept so the per-frame setActive queries no DOM
    this.ruler = el('div', { class: 'tl-ruler' });
    this.lane = el('div', { class: 'tl-lane' });
    this.lanes = { dom: el('div', { class: 'tl-lane arm dom', hidden: true }), ndom: el('div', { class: 'tl-lane arm ndom', hidden: true }) };
    this.head = el('div', { class: 'tl-playhead' });
    this.nmLane = el('div', { class: 'tl-nm' });
    this.track = el('div', { class: 'tl-track', role: 'slider', 'aria-label': 'playback position', tabindex: '0',
      'aria-valuemin': '0', 'aria-valuemax': '0', 'aria-valuenow': '0', 'aria-valuetext': formatTime(0) },
    this.ruler, this.lane, this.lanes.dom, this.lanes.ndom, this.nmLane, this.head);
    this.staleNote = el('p', { class: 'tl-stale', text: 'Out of date: the MMS has errors; this is the last valid one.', hidden: true });
    container.append(this.staleNote, this.track);
    this.container = container;
    // ←/→ (a frame), Home/End come from the editor's keys (keyboard.js); PageUp/PageDown: a second.
    this.track.addEventListener('keydown', (e) => {
      if (e.key !== 'PageUp' && e.key !== 'PageDown') return;
      e.preventDefault();
      const t = (this.time || 0) + (e.key === 'PageUp' ? 1 : -1);
      this.dispatchEvent(new CustomEvent('seek', { detail: { time: Math.min(Math.max(t, 0), this.duration) } }));
    });
    let dragging = false;
    const seekAt = (e) => {
      const r = this.track.getBoundingClientRect();
      const f = Math.min(Math.max((e.clientX - r.left) / r.width, 0), 1);
      this.dispatchEvent(new CustomEvent('seek', { detail: { time: f * this.duration } }));
    };
    this.track.addEventListener('pointerdown', (e) => { dragging = true; this.track.setPointerCapture(e.pointerId); seekAt(e); });
    this.track.addEventListener('pointermove', (e) => { if (dragging) seekAt(e); });
    this.track.addEventListener('pointerup', () => { dragging = false; });
  }

  /** rows: the animation's rows; arms: row -> [{side, gloss, hold}] (the GLB's extras.rows[].arms). */
  setRows(rows, duration, arms = new Map()) {
    this.rows = rows;
    this.duration = duration;
    this.track.setAttribute('aria-valuemax', duration.toFixed(2));
    const main = rows.filter(isMainRow);
    this.blocks = [];
    const split = main.some((r) => arms.has(Number(r.row)));
    this.lane.hidden = split;
    this.lanes.dom.hidden = !split;
    this.lanes.ndom.hidden = !split;
    if (split) {
      for (const side of ['dom', 'ndom']) {
        const label = el('span', { class: 'tl-lane-label', text: side === 'dom' ? 'dominant hand' : 'non-dominant hand' });
        this.lanes[side].replaceChildren(label, ...this._lane(main, duration, (r) => {
          const own = (arms.get(Number(r.row)) || []).find((a) => a.side === side);
          return own ? { gloss: own.gloss, hold: own.hold } : { gloss: r.gloss, hold: r.hold };
        }, side));
      }
      this.lane.replaceChildren();
    } else {
      this.lane.replaceChildren(...this._lane(main, duration, (r) => ({ gloss: r.gloss, hold: r.hold }), null));
      this.lanes.dom.replaceChildren();
      this.lanes.ndom.replaceChildren();
    }
    const pct = (t) => `${(100 * t) / (duration || 1)}%`;
    const step = duration > 20 ? 5 : duration > 8 ? 1 : 0.5;
    const ticks = [];
    for (let t = 0; t <= duration + 1e-6; t += step) {
      ticks.push(el('div', { class: 'tl-tick', style: `left:${pct(t)}` }, el('span', { text: `${+t.toFixed(1)}s` })));
    }
    this.ruler.replaceChildren(...ticks);
    this.setSelected(this.selectedRow);
  }

  /** The blocks of one lane: what(row) -> {gloss, hold} is what the lane shows for the row. */
  _lane(main, duration, what, side) {
    const pct = (t) => `${(100 * t) / (duration || 1)}%`;
    const blocks = [];
    main.forEach((r, i) => {
      const prevEnd = i === 0 ? 0 : main[i - 1].end;
      if (r.start - prevEnd > 1e-3) {
        blocks.push(el('div', { class: 'tl-transition', title: `transition ${(r.start - prevEnd).toFixed(2)} s`,
          style: `left:${pct(prevEnd)};width:${pct(r.start - prevEnd)}` }));
      }
      const { gloss, hold } = what(r);
      const narrow = (r.end - r.start) / (duration || 1) < 0.035; // too small for a label: tooltip only
      const block = el('div', { class: `tl-block${hold ? ' hold' : ''}${narrow ? ' narrow' : ''}`,
        dataset: side ? { row: String(r.row), arm: side } : { row: String(r.row) },
        title: `row ${r.row}${side ? ` (${side === 'dom' ? 'dominant' : 'non-dominant'} hand)` : ''}: ${gloss}  `
          + `${r.start.toFixed(2)}–${r.end.toFixed(2)} s${hold ? ' (hold)' : ''}`,
        style: `left:${pct(r.start)};width:${pct(Math.max(r.end - r.start, 0))}` },
      el('span', { class: 'tl-gloss', text: gloss }));
      block.addEventListener('pointerdown', () => this.dispatchEvent(new CustomEvent('select', { detail: { row: r.row } })));
      blocks.push(block);
      this.blocks.push({ row: Number(r.row), el: block });
    });
    return blocks;
  }

  /** Stale: the MMS has errors, so what is shown is the last valid realisation (greyed, said so). */
  setStale(stale) {
    this.container.classList.toggle('stale', stale);
    this.container.dataset.stale = String(stale);
    this.staleNote.hidden = !stale;
  }

  /** Spans of the GLB's extras.nonmanuals ({channel, value, start, end, ramp, rows}). */
  setNonmanuals(spans = []) {
    const channels = Object.keys(CHANNEL_COLOURS).filter((c) => spans.some((s) => s.channel === c));
    const duration = this.duration || 1;
    const pct = (t) => `${(100 * t) / duration}%`;
    const blocks = spans.map((s) => {
      const a = Math.max(s.start - s.ramp, 0);
      const b = Math.min(s.end + s.ramp, duration);
      const edge = (100 * Math.min(s.ramp, s.start - a)) / Math.max(b - a, 1e-9);
      const tail = (100 * Math.min(s.ramp, b - s.end)) / Math.max(b - a, 1e-9);
      const colour = CHANNEL_COLOURS[s.channel] || '#dee2e6';
      const block = el('div', { class: 'tl-span', dataset: { channel: s.channel, rows: s.rows.join(',') },
        title: `${s.channel}: ${s.value} · rows ${s.rows[0]}–${s.rows[s.rows.length - 1]} · ${s.start.toFixed(2)}–${s.end.toFixed(2)} s`,
        style: `left:${pct(a)};width:${pct(b - a)};top:${channels.indexOf(s.channel) * NM_LINE}px;`
          + `background:linear-gradient(90deg,transparent,${colour} ${edge}%,${colour} ${100 - tail}%,transparent)` },
      el('span', { class: 'tl-span-label', text: `${s.channel} ${s.value}` }));
      block.addEventListener('pointerdown', () => this.dispatchEvent(new CustomEvent('selectspan',
        { detail: { first: s.rows[0], last: s.rows[s.rows.length - 1] } })));
      return block;
    });
    this.nmLane.replaceChildren(...blocks);
    this.nmLane.style.height = `${channels.length * NM_LINE}px`;
    const base = this.lane.hidden ? 78 : 62;
    this.nmLane.style.top = `${base}px`;
    this.track.style.height = `${base + (channels.length ? channels.length * NM_LINE + 4 : 0)}px`;
  }

  setTime(t) {
    this.time = t;
    this.head.style.left = `${(100 * t) / (this.duration || 1)}%`;
    const now = t.toFixed(2);
    if (now !== this._now) { // the slider's value, for assistive technology
      this._now = now;
      this.track.setAttribute('aria-valuenow', now);
      this.track.setAttribute('aria-valuetext', `${formatTime(t)} of ${formatTime(this.duration)}`);
    }
  }

  setSelected(row) {
    this.selectedRow = row;
    for (const b of this.blocks) b.el.classList.toggle('selected', b.row === row);
  }

  setActive(rows) {
    const set = new Set(rows.map((r) => r.row));
    for (const b of this.blocks) b.el.classList.toggle('active', set.has(b.row));
  }
}
