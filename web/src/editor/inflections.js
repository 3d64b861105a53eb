// The MMS inflection groups as slider specs: columns, units, identity values and bounds come from the
// generated schema (converter/mms/columns.py); only the labels and the slider spans are the editor's
// (a comfortable range for a slider, always inside the format's bounds).
import SCHEMA from '../generated/schema.js';

// Per group: its label and the slider half-span per unit (cm, rad); scales slide over SCALE_SPAN.
const VIEW = {
  torsoreloc: { label: 'Torso', cm: 20, rad: 0.8 },
  headrot: { label: 'Head', rad: 1.2 },
  domshoulderreloc: { label: 'Shoulder · dom', cm: 8 },
  ndomshoulderreloc: { label: 'Shoulder · ndom', cm: 8 },
  domhandreloc: { label: 'Hand path · dom', cm: 30, rad: 3.14 },
  ndomhandreloc: { label: 'Hand path · ndom', cm: 30, rad: 3.14 },
  domhandrot: { label: 'Hand rotation · dom', rad: 3.14 },
  ndomhandrot: { label: 'Hand rotation · ndom', rad: 3.14 },
};
const SCALE_SPAN = [0.2, 2.5];
const STEP = { cm: 0.5, rad: 0.01, factor: 0.05 };
const UNIT_LABEL = { factor: '×' };

function param(view, c) {
  const span = view[c.unit];
  let [min, max] = c.unit === 'factor' ? SCALE_SPAN : span ? [-span, span] : [c.min, c.max];
  min = Math.max(min, c.min);
  max = Math.min(max, c.max);
  return { column: c.column, label: c.axis, unit: UNIT_LABEL[c.unit] || c.unit, min, max,
    step: STEP[c.unit] ?? 0.01, identity: c.identity };
}

export const INFLECTION_GROUPS = SCHEMA.inflection_groups.map((g) => {
  const view = VIEW[g.name] || { label: g.name };
  return { name: g.name, label: view.label, params: g.columns.map((c) => param(view, c)) };
});

/**
 * The cells to write when one parameter of a group is set to v in a row: a group is all-or-nothing
 * (the reader rejects a partly filled one), so an unfilled group gets its other columns at their
 * identity values (the sign as recorded). `get(column)` reads the row's current cell.
 */
export function groupValues(group, get, column, v) {
  const values = {};
  const filled = group.params.every((p) => String(get(p.column)).trim() !== '');
  if (!filled) {
    for (const q of group.params) {
      const cur = String(get(q.column)).trim();
      values[q.column] = cur === '' ? q.identity : cur;
    }
  }
  values[column] = v;
  return values;
}
