// Which MMS rows play at a time, and which row boundaries playback crossed between two times.

/** A row that is a sign of its own (not one of the parts a row was split into, which carry part_of). */
export const isMainRow = (r) => r.part_of === null || r.part_of === undefined;

/**
 * The rows a caption shows of the rows playing: those the server captioned (each animation row carries
 * `caption`, converter/captions.py: holds, empty and zero-length rows have none). No rule of its own.
 */
export function captionRows(rows) {
  return rows.filter((r) => typeof r.caption === 'string' && r.caption !== '');
}

/** Rows whose span [start, end) contains t (the last row also at t = end), in row order. */
export function rowsAt(rows, t) {
  const last = rows.length ? Math.max(...rows.map((r) => r.end)) : 0;
  return rows.filter((r) => (r.start <= t && t < r.end) || (t >= last && r.end === last && r.start <= t));
}

/**
 * glossstart / glossend events for playback from a to b (a < b), in time order (row order on ties,
 * a row's end before the next one's start). inclusive: a boundary exactly at a counts (after a seek).
 */
export function crossings(rows, a, b, inclusive) {
  const inside = (x) => (inclusive ? x >= a : x > a) && x <= b;
  const events = [];
  rows.forEach((r, i) => {
    const detail = { row: r.row, gloss: r.gloss, start: r.start, end: r.end };
    if (inside(r.start)) events.push({ time: r.start, order: 1, i, type: 'glossstart', detail });
    if (inside(r.end) && r.end > a) events.push({ time: r.end, order: 0, i, type: 'glossend', detail });
  });
  events.sort((x, y) => x.time - y.time || x.order - y.order || x.i - y.i);
  return events;
}
