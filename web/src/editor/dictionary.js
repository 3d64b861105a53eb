// Dictionary browser: search the server's glosses (and the German words of signs made from notation);
// insert a row or preview the sign alone; a sign made from HamNoSys shows its notation beside the preview.
import { el } from './dom.js';

/** A gloss's provenance as one line: its source (text, or file with package and version) and licence. */
export function describeSource(item) {
  const src = item.source;
  const text = typeof src === 'string' ? src : (src?.text || [src?.file, src?.package, src?.version].filter(Boolean).join(' '));
  return [text, item.licence].filter(Boolean).join(' · ');
}

/** GET /api/dictionary's {glosses: [{gloss, class, duration, source, licence, recorded, ...}]} as the
 * panel's entries; `recorded` is false for authored or synthesised clips. */
export function normaliseDictionary(data) {
  return (data?.glosses || []).map((item) => ({ gloss: String(item.gloss), duration: item.duration,
    source: describeSource(item), recorded: item.recorded === true, cls: item.class,
    words: Array.isArray(item.words) ? item.words.map(String) : [],
    hamnosys: item.hamnosys || '', hamnosysNames: item.hamnosys_names || '', signwriting: item.signwriting || '',
    description: item.description || '' }));
}

/** Entries whose gloss, German words or description contain the query (case-insensitive); the
 * gloss matches come first, then the words, then the descriptions. */
export function searchDictionary(entries, query) {
  const q = query.trim().toLowerCase();
  if (!q) return entries;
  const rank = (e) => {
    if (e.gloss.toLowerCase().includes(q)) return 0;
    if (e.words.some((w) => w.toLowerCase().includes(q))) return 1;
    return e.description.toLowerCase().includes(q) ? 2 : -1;
  };
  const ranked = entries.map((e) => [rank(e), e]).filter(([r]) => r >= 0);
  return ranked.sort((a, b) => a[0] - b[0]).map(([, e]) => e); // stable: alphabetical within a rank
}

export class DictionaryPanel extends EventTarget {
  constructor(container, api) {
    super();
    this.api = api;
    this.entries = [];
    this.search = el('input', { type: 'search', class: 'dict-search', placeholder: 'Search glosses, words, descriptions…',
      'aria-label': 'search the dictionary', oninput: () => this.render() });
    this.count = el('div', { class: 'dict-count' });
    this.detail = el('div', { class: 'dict-detail', hidden: true });
    this.list = el('ul', { class: 'dict-list' });
    container.append(this.search, this.count, this.detail, this.list);
  }

  /** The notation of an entry made from HamNoSys: SiGML symbol names, SignWriting, German words. */
  async showNotation(e) {
    if (!e.hamnosys && !e.signwriting) {
      this.detail.hidden = true;
      return;
    }
    const parts = [el('div', { class: 'dict-detail-gloss', text: e.gloss })];
    if (e.words.length) parts.push(el('div', { class: 'dict-words', text: e.words.join(', ') }));
    if (e.signwriting) {
      const { signWritingSvg } = await import('./signwriting.js');
      const svg = signWritingSvg(e.signwriting);
      if (svg) parts.push(el('div', { class: 'dict-sw', title: `SignWriting (FSW) ${e.signwriting}` }, svg));
    }
    if (e.hamnosysNames) {
      parts.push(el('div', { class: 'dict-ham', title: 'HamNoSys, as SiGML symbol names', text: e.hamnosysNames }));
    }
    if (e.description) parts.push(el('div', { class: 'dict-desc', text: e.description }));
    this.detail.replaceChildren(...parts);
    this.detail.hidden = false;
  }

  async load() {
    try {
      this.entries = normaliseDictionary(await this.api.dictionary());
      this.entries.sort((a, b) => a.gloss.localeCompare(b.gloss));
    } catch (err) {
      this.count.textContent = `Dictionary unavailable: ${err.message}`;
      return;
    }
    this.render();
  }

  render() {
    const hits = searchDictionary(this.entries, this.search.value);
    const shown = hits.slice(0, 300);
    this.count.textContent = `${hits.length} of ${this.entries.length} glosses${hits.length > shown.length ? ` (first ${shown.length} shown)` : ''}`;
    this.list.replaceChildren(...shown.map((e) => el('li', { class: 'dict-item', dataset: { gloss: e.gloss } },
      el('span', { class: 'dict-gloss', text: e.gloss, title: e.words.length ? `${e.gloss}: ${e.words.join(', ')}` : e.gloss }),
      el('span', { class: `dict-kind ${e.recorded ? 'recorded' : 'synthetic'}`, text: e.recorded ? 'rec' : 'syn',
        title: `${e.recorded ? 'recorded from a signer' : 'synthetic (authored, not recorded)'}${e.source ? `: ${e.source}` : ''}` }),
      el('span', { class: 'dict-dur', text: Number.isFinite(e.duration) ? `${e.duration.toFixed(2)} s` : '' }),
      el('button', { class: 'icon-btn', title: `Preview ${e.gloss}`, 'aria-label': `preview ${e.gloss}`, text: '▶',
        onclick: () => { this.showNotation(e); this.dispatchEvent(new CustomEvent('preview', { detail: e })); } }),
      el('button', { class: 'icon-btn', title: `Insert ${e.gloss} as a row`, 'aria-label': `insert ${e.gloss}`, text: '+',
        onclick: () => this.dispatchEvent(new CustomEvent('insert', { detail: e })) }))));
  }
}
