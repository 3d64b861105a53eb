// Tiny DOM helpers: elements are built with text content only (MMS data never becomes HTML).

export function el(tag, props = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') node.className = v;
    else if (k === 'text') node.textContent = v;
    else if (k === 'dataset') Object.assign(node.dataset, v);
    else if (k.startsWith('on') && typeof v === 'function') node.addEventListener(k.slice(2), v);
    else if (k in node && typeof v !== 'string') node[k] = v;
    else node.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children.flat()) if (c !== null && c !== undefined && c !== false) node.append(c);
  return node;
}

export function debounce(fn, ms) {
  let id = null;
  const wrapped = (...args) => { clearTimeout(id); id = setTimeout(() => fn(...args), ms); };
  wrapped.cancel = () => clearTimeout(id);
  return wrapped;
}

export function formatTime(t) {
  const s = Math.max(0, t || 0);
  const m = Math.floor(s / 60);
  return `${m}:${(s - m * 60).toFixed(2).padStart(5, '0')}`;
}

/** A diagnostic as one line: where (the table's row and the CSV gutter's line, both), what, how to fix. */
export function diagText(d) {
  const place = d.row ? `row ${d.row}${d.line ? ` (line ${d.line})` : ''}` : d.line ? `line ${d.line}` : null;
  const where = [place, d.column || null].filter(Boolean).join(', ');
  return `${where ? `${where}: ` : ''}${d.message || 'problem'}${d.hint ? ` (${d.hint})` : ''}`;
}

/** File-level first, then by row; errors before warnings within a row; otherwise as the server said. */
export function sortDiagnostics(diags) {
  const rank = (d) => [d.row ?? 0, d.severity === 'warning' ? 1 : 0];
  return diags.map((d, i) => ({ d, i })).sort((a, b) => {
    const [ra, sa] = rank(a.d);
    const [rb, sb] = rank(b.d);
    return ra - rb || sa - sb || a.i - b.i;
  }).map((x) => x.d);
}
