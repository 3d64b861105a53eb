// CSV text <-> table model for the editor, split as converter/mms/csvtext.py splits it (the shared
// vectors in tests/vectors/csv/ hold both to one behaviour): lines above the header of only
// separators are blank; the separator is the most frequent of , ; TAB in the header line outside
// quoted cells (',' on ties); RFC 4180 quoting. The server remains the judge of validity.

const SEPARATOR_ONLY = /^[ \t,;]*$/;

export function detectDelimiter(text) {
  const lines = String(text ?? '').replace(/^\uFEFF/, '').split(/\r\n|\r|\n/);
  const header = lines.find((l) => !SEPARATOR_ONLY.test(l)) || '';
  const unquoted = header.split('"').filter((_, i) => i % 2 === 0).join('');
  const counts = [',', ';', '\t'].map((d) => [d, unquoted.split(d).length - 1]);
  counts.sort((a, b) => b[1] - a[1]);
  return counts[0][1] > 0 ? counts[0][0] : ',';
}

/** Records of the text with their 1-based spreadsheet line (the record's number: a quoted cell may span text lines). */
function records(text, delimiter) {
  const out = [];
  let field = '';
  let record = [];
  let quoted = false;
  let sawQuote = false;
  const endRecord = () => {
    record.push(field);
    out.push({ cells: record, line: out.length + 1, blank: !sawQuote && record.every((c) => c.trim() === ''),
      separatorsOnly: !sawQuote && record.every((c) => SEPARATOR_ONLY.test(c)) });
    record = []; field = ''; sawQuote = false;
  };
  for (let i = 0; i < text.length; i++) {
    const ch = text[i];
    if (quoted) {
      if (ch === '"') {
        if (text[i + 1] === '"') { field += '"'; i++; } else quoted = false;
      } else field += ch;
    } else if (ch === '"' && field === '') { quoted = true; sawQuote = true; }
    else if (ch === delimiter) { record.push(field); field = ''; }
    else if (ch === '\n' || ch === '\r') {
      if (ch === '\r' && text[i + 1] === '\n') i++;
      endRecord();
    } else field += ch;
  }
  if (field !== '' || record.length) endRecord();
  return out;
}

/** {delimiter, header, rows (string[][] padded to the header), lines (spreadsheet line of each row), headerLine}. */
export function parseCsv(text) {
  const clean = String(text ?? '').replace(/^\uFEFF/, '');
  const delimiter = detectDelimiter(clean);
  const all = records(clean, delimiter);
  let first = 0; // above the header, a record of only separators is a blank line too
  while (first < all.length && (all[first].blank || all[first].separatorsOnly)) first++;
  const recs = all.slice(first).filter((r) => !r.blank);
  if (!recs.length) return { delimiter, header: [], rows: [], lines: [], headerLine: 1 };
  const [head, ...body] = recs;
  const header = head.cells.map((c) => c.trim());
  const width = Math.max(header.length, ...body.map((r) => r.cells.length));
  while (header.length < width) header.push('');
  const rows = body.map((r) => { const c = r.cells.slice(); while (c.length < width) c.push(''); return c; });
  return { delimiter, header, rows, lines: body.map((r) => r.line), headerLine: head.line };
}

function quote(cell, delimiter) {
  const s = String(cell ?? '');
  return /["\r\n]/.test(s) || s.includes(delimiter) ? `"${s.replace(/"/g, '""')}"` : s;
}

export function serializeCsv({ delimiter = ',', header, rows }) {
  const lines = [header, ...rows].map((r) => r.map((c) => quote(c, delimiter)).join(delimiter));
  return `${lines.join('\n')}\n`;
}
