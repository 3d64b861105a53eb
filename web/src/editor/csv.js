// CSV text <-> table model for the editor (RFC 4180 quoting; ',' ';' or tab detected from the header).
// The server remains the judge of validity; this only splits cells so the table view can edit them.

export function detectDelimiter(text) {
  const first = text.replace(/^\uFEFF/, '').split(/\r?\n/).find((l) => l.trim() !== '') || '';
  const counts = [',', ';', '\t'].map((d) => [d, first.split(d).length - 1]);
  counts.sort((a, b) => b[1] - a[1]);
  return counts[0][1] > 0 ? counts[0][0] : ',';
}

/** Records of the text with the 1-based text line each one starts on. */
function records(text, delimiter) {
  const out = [];
  let field = '';
  let record = [];
  let quoted = false;
  let line = 1;
  let startLine = 1;
  let sawQuote = false;
  const endRecord = () => {
    record.push(field);
    out.push({ cells: record, line: startLine, blank: !sawQuote && record.every((c) => c.trim() === '') });
    record = []; field = ''; sawQuote = false;
  };
  for (let i = 0; i < text.length; i++) {
    const ch = text[i];
    if (quoted) {
      if (ch === '"') {
        if (text[i + 1] === '"') { field += '"'; i++; } else quoted = false;
      } else {
        if (ch === '\n') line++;
        field += ch;
      }
    } else if (ch === '"' && field === '') { quoted = true; sawQuote = true; }
    else if (ch === delimiter) { record.push(field); field = ''; }
    else if (ch === '\n' || ch === '\r') {
      if (ch === '\r' && text[i + 1] === '\n') i++;
      endRecord();
      line++;
      startLine = line;
    } else field += ch;
  }
  if (field !== '' || record.length) endRecord();
  return out;
}

/** {delimiter, header, rows (string[][] padded to the header), lines (text line of each row)}. */
export function parseCsv(text) {
  const clean = String(text ?? '').replace(/^\uFEFF/, '');
  const delimiter = detectDelimiter(clean);
  const recs = records(clean, delimiter).filter((r) => !r.blank);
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
