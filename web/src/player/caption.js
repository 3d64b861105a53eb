// The current gloss and its row's inflections, over the view (text only: MMS data never becomes HTML).
import { captionRows, captionText } from './rows.js';

export class Caption {
  constructor(container) {
    this.el = document.createElement('div');
    this.el.className = 'mmsp-caption';
    this.el.setAttribute('aria-live', 'polite');
    container.appendChild(this.el);
    this._key = null;
  }

  show(rows) {
    const shown = captionRows(rows);
    const key = shown.map((r) => `${r.row}:${captionText(r)}`).join('|');
    if (key === this._key) return;
    this._key = key;
    this.el.replaceChildren();
    for (const r of shown) {
      const line = document.createElement('div');
      line.className = 'mmsp-caption-line';
      const gloss = document.createElement('span');
      gloss.className = 'mmsp-gloss';
      gloss.textContent = captionText(r);
      line.appendChild(gloss);
      const infl = r.inflections || [];
      for (const name of infl) {
        const chip = document.createElement('span');
        chip.className = 'mmsp-chip';
        chip.textContent = name;
        line.appendChild(chip);
      }
      this.el.appendChild(line);
    }
    this.el.hidden = shown.length === 0;
  }

  set visible(on) { this.el.style.display = on ? '' : 'none'; }

  dispose() { this.el.remove(); }
}
