// Timeline under the view: one block per row (gloss; holds marked), transitions between, a ruler,
// the playhead; click or drag to seek, click a block to select its row. Below, the non-manual lane:
// one line per channel, a block per span with its onset and offset; click one to select its rows.
import { isMainRow } from '../player/index.js';
import { el } from './dom.js';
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
    this.head = el('div', { class: 'tl-playhead' });
    this.nmLane = el('div', { class: 'tl-nm', 'aria-label': 'non-manual spans' });
    this.track = el('div', { class: 'tl-track', role: 'slider', 'aria-label': 'timeline', tabindex: '-1' },
      this.ruler, this.lane, this.nmLane, this.head);
    container.append(this.track);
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

  setRows(rows, duration) {
    this.rows = rows;
    this.duration = duration;
    const pct = (t) => `${(100 * t) / (duration || 1)}%`;
    const main = rows.filter(isMainRow);
    const blocks = [];
    this.blocks = [];
    main.forEach((r, i) => {
      const prevEnd = i === 0 ? 0 : main[i - 1].end;
      if (r.start - prevEnd > 1e-3) {
        blocks.push(el('div', { class: 'tl-transition', title: `transition ${(r.start - prevEnd).toFixed(2)} s`,
          style: `left:${pct(prevEnd)};width:${pct(r.start - prevEnd)}` }));
      }
      const narrow = (r.end - r.start) / (duration || 1) < 0.035; // too small for a label: tooltip only
      const block = el('div', { class: `tl-block${r.hold ? ' hold' : ''}${narrow ? ' narrow' : ''}`, dataset: { row: String(r.row) },
        title: `row ${r.row}: ${r.gloss}  ${r.start.toFixed(2)}–${r.end.toFixed(2)} s${r.hold ? ' (hold)' : ''}`,
        style: `left:${pct(r.start)};width:${pct(Math.max(r.end - r.start, 0))}` },
      el('span', { class: 'tl-gloss', text: r.gloss }));
      block.addEventListener('pointerdown', () => this.dispatchEvent(new CustomEvent('select', { detail: { row: r.row } })));
      blocks.push(block);
      this.blocks.push({ row: Number(r.row), el: block });
    });
    this.lane.replaceChildren(...blocks);
    const step = duration > 20 ? 5 : duration > 8 ? 1 : 0.5;
    const ticks = [];
    for (let t = 0; t <= duration + 1e-6; t += step) {
      ticks.push(el('div', { class: 'tl-tick', style: `left:${pct(t)}` }, el('span', { text: `${+t.toFixed(1)}s` })));
    }
    this.ruler.replaceChildren(...ticks);
    this.setSelected(this.selectedRow);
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
    this.track.style.height = `${62 + (channels.length ? channels.length * NM_LINE + 4 : 0)}px`;
  }

  setTime(t) { this.head.style.left = `${(100 * t) / (this.duration || 1)}%`; }

  setSelected(row) {
    this.selectedRow = row;
    for (const b of this.blocks) b.el.classList.toggle('selected', b.row === row);
  }

  setActive(rows) {
    const set = new Set(rows.map((r) => r.row));
    for (const b of this.blocks) b.el.classList.toggle('active', set.has(b.row));
  }
}
