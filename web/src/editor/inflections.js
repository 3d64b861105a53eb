// The MMS inflection groups with slider ranges in their MMS units (cm, rad, factor).

const CM = (r) => ({ unit: 'cm', min: -r, max: r, step: 0.5, identity: 0 });
const RAD = (r) => ({ unit: 'rad', min: -r, max: r, step: 0.01, identity: 0 });
const SCALE = { unit: '×', min: 0.2, max: 2.5, step: 0.05, identity: 1 };

const axes = (prefix, names, spec) => names.map((a) => ({ column: `${prefix}${a}`, label: a, ...spec }));

function handReloc(prefix) {
  return [...axes(prefix, ['x', 'y', 'z'], CM(30)), ...axes(prefix, ['ax', 'ay', 'az'], RAD(3.14)),
    ...axes(prefix, ['sx', 'sy', 'sz'], SCALE)];
}

export const INFLECTION_GROUPS = [
  { name: 'torsoreloc', label: 'Torso', params: [...axes('torsoreloc', ['x', 'y', 'z'], CM(20)), ...axes('torsoreloc', ['ax', 'ay', 'az'], RAD(0.8))] },
  { name: 'headrot', label: 'Head', params: axes('headrot', ['x', 'y', 'z'], RAD(1.2)) },
  { name: 'domshoulderreloc', label: 'Shoulder · dom', params: axes('domshoulderreloc', ['x', 'y', 'z'], CM(8)) },
  { name: 'ndomshoulderreloc', label: 'Shoulder · ndom', params: axes('ndomshoulderreloc', ['x', 'y', 'z'], CM(8)) },
  { name: 'domhandreloc', label: 'Hand path · dom', params: handReloc('domhandreloc') },
  { name: 'ndomhandreloc', label: 'Hand path · ndom', params: handReloc('ndomhandreloc') },
  { name: 'domhandrot', label: 'Hand rotation · dom', params: axes('domhandrot', ['x', 'y', 'z'], RAD(3.14)) },
  { name: 'ndomhandrot', label: 'Hand rotation · ndom', params: axes('ndomhandrot', ['x', 'y', 'z'], RAD(3.14)) },
];
