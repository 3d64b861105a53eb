// Timeline under the view: one block per row (gloss; holds marked), transitions between, a ruler,
// the playhead; click or drag to seek, click a block to select its row.
import { isMainRow } from '../player/index.js';
import { el } from './dom.js';

export class Timeline extends EventTarget {
  constructor(container) {
    super();
    this.duration = 0;
    this.rows = [];
    this.blocks = []; // [{row, el}] of the lane, kept so the per-frame setActive queries no DOM
    this.ruler = el('div', { class: 'tl-ruler' });
    this.lane = el('div', { class: 'tl-lane' });
    this.head = el('div', { class: 'tl-playhead' });
    this.track = el('div', { class: 'tl-track', role: 'slider', 'aria-label': 'timeline', tabindex: '-1' },
      this.ruler, this.lane, this.head);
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
