// The CSV text view: a textarea with a line-number gutter that marks the lines with diagnostics.
import { diagText, el } from './dom.js';

export class TextView {
  constructor(container, doc) {
    this.doc = doc;
    this.gutter = el('div', { class: 'gutter', 'aria-hidden': 'true' });
    this.area = el('textarea', { class: 'csv-text', spellcheck: false, wrap: 'off', 'aria-label': 'MMS as CSV text',
      placeholder: 'maingloss,duration,transition\nINDEX,100%,0.5',
      oninput: () => { this.doc.setText(this.area.value, 'text'); this._gutter(); },
      onscroll: () => { this.gutter.scrollTop = this.area.scrollTop; } });
    container.append(el('div', { class: 'text-wrap' }, this.gutter, this.area));
    doc.addEventListener('change', (e) => { if (e.detail.source !== 'text') this.render(); });
    this.diags = [];
    this.render();
  }

  render() {
    if (this.area.value !== this.doc.text) this.area.value = this.doc.text;
    this._gutter();
  }

  setDiagnostics(diags) { this.diags = diags; this._gutter(); }

  _gutter() {
    const n = Math.max(1, this.area.value.split('\n').length);
    const marks = new Map();
    const { lines } = this.doc.model;
    for (const d of this.diags) {
      const line = d.row ? lines[d.row - 1] ?? d.line : d.line;
      if (!line) continue;
      const prev = marks.get(line);
      marks.set(line, { sev: prev?.sev === 'error' || d.severity !== 'warning' ? 'error' : 'warning',
        text: prev ? `${prev.text}\n${diagText(d)}` : diagText(d) });
    }
    // Rebuilt only when the line count or the marks changed (a slider's edit changes neither).
    const key = `${n}\u0000${JSON.stringify([...marks])}`;
    if (key === this._gutterKey) return;
    this._gutterKey = key;
    const items = [];
    for (let i = 1; i <= n; i++) {
      const m = marks.get(i);
      items.push(el('div', { class: m ? `ln ${m.sev}` : 'ln', title: m?.text, text: String(i) }));
    }
    this.gutter.replaceChildren(...items);
    this.gutter.scrollTop = this.area.scrollTop;
  }
}
