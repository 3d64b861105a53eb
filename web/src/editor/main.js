// The editor page: MMS text and table in sync, server diagnostics as you type, the realisation
// playing as soon as it is valid, timeline, dictionary, inflection tuning, downloads, sharing, keyboard.
// One request per edit (POST /api/edit): the animation and its diagnostics come back together.
import { cameraLabel, isMainRow, MmsApi, MmsPlayer, readAnimationGlb } from '../player/index.js';
import { debounce, diagText, el, formatTime, sortDiagnostics } from './dom.js';
import { DictionaryPanel } from './dictionary.js';
import { MmsDocument } from './document.js';
import { downloadRealization, openVideoDialog, saveBlob } from './downloads.js';
import { coalesce, requestEdit } from './edit.js';
import { installKeyboard } from './keyboard.js';
import { TableView } from './table.js';
import { decodeMms, fragmentMms, openShareDialog } from './share.js';
import { TextView } from './textview.js';
import { Timeline } from './timeline.js';
import { TuningPanel } from './tuning.js';
import SCHEMA from '../generated/schema.js';

const $ = (id) => document.getElementById(id);
const api = new MmsApi('');
const doc = new MmsDocument('');
const player = new MmsPlayer($('view'), { avatarUrl: api.avatarUrl });
player.canvas.setAttribute('role', 'img');
player.canvas.setAttribute('aria-label', 'the signing avatar playing the MMS');
const table = new TableView($('table-view'), doc);
const text = new TextView($('text-view'), doc);
const timeline = new Timeline($('timeline'));
const dictionary = new DictionaryPanel($('dictionary'), api);
const tuning = new TuningPanel($('tuning'), doc);
let baseName = 'mms';

// ---- state shared with tests and the benchmark ----
// requests: /api/edit calls made (one per edit); preview: the gloss previewed, or null; stale: the
// view shows the last valid realisation while the MMS has errors.
const state = { checks: 0, realized: 0, requests: 0, lastDiagnostics: [], valid: false, busy: false, seq: 0,
  preview: null, stale: false };
window.mmsEditor = { player, doc, state, api, timeline, setText: (t) => doc.setText(t, 'load'), chooseAvatar };

// ---- options ----
// The timing modes are the format's (converter/mms, through the generated schema), not a copy here.
$('opt-mode').replaceChildren(...SCHEMA.modes.map((m) => el('option', { value: m }, m)));
// The planning options (what /api/check takes; the server refuses a parameter a route does not use).
function planParams() {
  return {
    mode: $('opt-mode').value === 'auto' ? undefined : $('opt-mode').value,
    without_inflection: $('opt-noinfl').checked,
    ignore_gloss_duration: $('opt-ignoredur').checked,
  };
}

function realizeParams() {
  return { ...planParams(), mirror: $('opt-mirror').checked };
}

// ---- one request per edit (latest edit wins; at most one in flight, edits meanwhile collapse) ----
// The document's own realisation, kept while a dictionary preview plays: {animation, info, arms, handPaths}.
let docShown = null;

function armsOf(rowExtras) {
  const map = new Map();
  for (const r of rowExtras) if (Array.isArray(r.arms) && r.arms.length) map.set(Number(r.row), r.arms);
  return map;
}

function showRealization(shown, { keepTime }) {
  const wasPlaying = !player.paused;
  // the paths first: the frame setAnimation draws shows them (one draw per edit, not a second one);
  // an answer without paths (hidden) leaves none of an older realisation behind
  player.setHandPaths(shown.handPaths || null);
  const info = player.setAnimation(shown.animation, { keepTime, avatarWarnings: shown.avatarWarnings });
  timeline.setRows(info.rows, info.duration, shown.arms);
  timeline.setNonmanuals(info.nonmanuals);
  timeline.setTime(player.currentTime);
  return { info, wasPlaying };
}

let docStatus = ['idle', 'Type or paste an MMS, or open an example.']; // the document's status, for after a preview

function setStale(stale) {
  stale = stale && !state.preview; // a preview is fresh; the document's staleness shows again after it
  state.stale = stale;
  $('stale-note').hidden = !stale;
  document.querySelector('.view-wrap').classList.toggle('stale', stale);
  document.querySelector('.view-wrap').dataset.stale = String(stale);
  timeline.setStale(stale);
}

const plural = (n, word) => `${n} ${word}${n === 1 ? '' : 's'}`;

const BUSY_AFTER_MS = 300;

async function runEdit({ keepTime }) {
  const seq = ++state.seq;
  const mms = doc.text;
  if (!mms.trim()) {
    showDiagnostics([]);
    setStatus('idle', 'Type or paste an MMS, or open an example.');
    return;
  }
  // Most answers come within a few frames: "Updating…" shows only for a slow one. Set at once, the
  // status changed twice per slider step, and each change repainted the page (in software rendering,
  // CPU taken from the server computing the answer) to tell nothing.
  const busy = state.preview ? null : setTimeout(() => setStatus('busy', 'Updating…'), BUSY_AFTER_MS);
  let result;
  try {
    state.requests++;
    result = await requestEdit(api, mms, realizeParams(), { rig: player.avatarRig, paths: player.handPathsVisible });
  } catch (err) {
    if (seq === state.seq) setStatus('error', err.message);
    return;
  } finally {
    clearTimeout(busy);
  }
  if (seq !== state.seq) return;
  state.checks++;
  const errors = result.ok ? [] : result.errors;
  const diags = sortDiagnostics([...errors.map((d) => ({ severity: 'error', ...d })),
    ...(result.warnings || []).map((d) => ({ severity: 'warning', ...d }))]);
  showDiagnostics(diags);
  state.valid = result.ok;
  if (!result.ok) {
    setStale(Boolean(docShown));
    docStatus = ['error', plural(errors.length, 'error')];
    if (!state.preview) setStatus(...docStatus);
    return;
  }
  await player.ready;
  if (seq !== state.seq) return;
  docShown = { animation: readAnimationGlb(result.gltf), arms: armsOf(result.rowExtras), handPaths: result.handPaths,
    avatarWarnings: result.avatarWarnings };
  setStale(false);
  state.preview = null; // an edit of the document ends a preview
  const { info, wasPlaying } = showRealization(docShown, { keepTime });
  state.realized++;
  const warn = diags.length - errors.length;
  docStatus = ['ok', `${plural(info.rows.filter(isMainRow).length, 'row')} · ${info.duration.toFixed(2)} s${warn ? ` · ${plural(warn, 'warning')}` : ''}`];
  setStatus(...docStatus);
  if (!keepTime || wasPlaying) player.play();
  document.body.dataset.realized = String(state.realized);
}

const refresh = coalesce(runEdit, (a, b) => ({ keepTime: a.keepTime && b.keepTime }));
const refreshSoon = debounce(() => refresh({ keepTime: false }), 300);
doc.addEventListener('change', (e) => {
  const src = e.detail.source;
  // A slider is sent at once (the coalescing keeps one request in flight); typing waits for a pause.
  if (src.startsWith('tuning')) { refreshSoon.cancel(); refresh({ keepTime: true }); } else refreshSoon();
});

/** Back from a dictionary preview to the document's own realisation (Play after a preview plays it). */
function leavePreview() {
  if (!state.preview) return false;
  state.preview = null;
  if (docShown) showRealization(docShown, { keepTime: false });
  else { player.pause(); timeline.setRows([], 0); timeline.setNonmanuals([]); }
  setStale(!state.valid && Boolean(docShown));
  setStatus(...docStatus);
  return true;
}

// ---- diagnostics + status ----
function showDiagnostics(diags) {
  // One numbering: the row (as the table counts) and the line (as the CSV gutter counts) of the text.
  const lines = doc.model.lines || [];
  const shown = diags.map((d) => (d.row && lines[d.row - 1] ? { ...d, line: lines[d.row - 1] } : d));
  state.lastDiagnostics = shown;
  table.setDiagnostics(shown);
  text.setDiagnostics(shown);
  $('diagnostics').replaceChildren(...shown.map((d) => el('li', { class: `diag ${d.severity || 'error'}` },
    el('button', { class: 'diag-go', type: 'button', title: d.row ? 'Go to the cell' : undefined,
      onclick: () => { if (d.row) { switchTab('table'); table.focusCell(d.row, d.column); } } },
    el('span', { class: 'diag-sev', text: d.severity === 'warning' ? 'Warning' : 'Error' }),
    el('span', { class: 'diag-msg', text: diagText(d) })))));
}

function setStatus(kind, message) {
  const s = $('status');
  s.dataset.kind = kind;
  s.textContent = message;
}

let toastTimer = null;
function toast(message) {
  const t = $('toast');
  t.textContent = message;
  t.hidden = false;
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => { t.hidden = true; }, 4000);
}

// ---- tabs (WAI-ARIA tabs: aria-selected, roving tabindex, arrow keys move between tabs) ----
function tabSet(attr, panelAttr) {
  const tabs = [...document.querySelectorAll(`[${attr}]`)];
  const key = (b) => b.getAttribute(attr);
  const select = (name, focus = false) => {
    for (const b of tabs) {
      const on = key(b) === name;
      b.classList.toggle('active', on);
      b.setAttribute('aria-selected', String(on));
      b.tabIndex = on ? 0 : -1;
      if (on && focus) b.focus();
    }
    for (const p of document.querySelectorAll(`[${panelAttr}]`)) p.hidden = p.getAttribute(panelAttr) !== name;
  };
  for (const b of tabs) {
    b.addEventListener('click', () => select(key(b)));
    b.addEventListener('keydown', (e) => {
      const i = tabs.indexOf(b);
      const j = { ArrowRight: i + 1, ArrowLeft: i - 1, Home: 0, End: tabs.length - 1 }[e.key];
      if (j === undefined) return;
      e.preventDefault();
      e.stopPropagation();
      select(key(tabs[(j + tabs.length) % tabs.length]), true);
    });
  }
  return select;
}
const switchTab = tabSet('data-tab', 'data-panel');
const switchSide = tabSet('data-side', 'data-sidepanel');

// ---- selection (table, timeline, tuning stay on one row) ----
function selectRow(index) {
  table.select(index, { silent: true });
  tuning.setRow(index);
  timeline.setSelected(index + 1);
}
table.addEventListener('select', (e) => selectRow(e.detail.index));
timeline.addEventListener('select', (e) => { selectRow(e.detail.row - 1); switchSide('tuning'); });
timeline.addEventListener('seek', (e) => player.seek(e.detail.time));
timeline.addEventListener('selectspan', (e) => {
  selectRow(e.detail.first - 1);
  tuning.setRange(e.detail.first - 1, e.detail.last - 1);
  switchSide('tuning');
});

// ---- player wiring ----
const playBtn = $('play');
const syncPlay = () => {
  playBtn.classList.toggle('playing', !player.paused);
  playBtn.setAttribute('aria-label', player.paused ? 'play' : 'pause');
};
player.addEventListener('play', syncPlay);
player.addEventListener('pause', syncPlay);
syncPlay();
playBtn.addEventListener('click', () => {
  if (leavePreview()) { player.play(); return; }
  player.toggle();
});
player.addEventListener('timeupdate', (e) => {
  $('time').textContent = `${formatTime(e.detail.time)} / ${formatTime(player.duration)}`;
  timeline.setTime(e.detail.time);
  timeline.setActive(player.activeRows());
});
$('speed').addEventListener('change', (e) => { player.playbackRate = Number(e.target.value); });
$('loop').addEventListener('change', (e) => { player.loop = e.target.checked; });
$('skeleton').addEventListener('change', (e) => { player.skeletonVisible = e.target.checked; });
$('paths').addEventListener('change', (e) => {
  player.handPathsVisible = e.target.checked;
  if (e.target.checked && state.valid && !docShown?.handPaths) refresh({ keepTime: true });
});
for (const name of player.cameraPresets) {
  const b = el('button', { class: `seg${name === 'front' ? ' active' : ''}`, text: cameraLabel(name), dataset: { camera: name },
    'aria-pressed': String(name === 'front'),
    onclick: () => {
      player.setCamera(name);
      for (const x of $('cameras').children) {
        x.classList.toggle('active', x === b);
        x.setAttribute('aria-pressed', String(x === b));
      }
    } });
  $('cameras').append(b);
}
installKeyboard(player, () => {
  $('speed').value = String(player.playbackRate);
}, { beforePlay: () => leavePreview() });

// ---- rows: add, dictionary insert/preview ----
function insertGloss(gloss) {
  if (!doc.header.length) doc.ensureColumns(['maingloss', 'duration', 'transition']);
  const at = table.selected >= 0 ? table.selected + 1 : doc.rows.length;
  const values = { maingloss: gloss };
  if (doc.column('duration') >= 0) values.duration = '100%';
  if (doc.column('transition') >= 0) values.transition = '0.4';
  doc.insertRow(at, values);
  selectRow(at);
}
$('add-row').addEventListener('click', () => insertGloss(''));
dictionary.addEventListener('insert', (e) => insertGloss(e.detail.gloss));
// A preview plays the sign alone without touching the document: its realisation is kept (docShown)
// and comes back with Play, the next edit, or "Back to your MMS".
dictionary.addEventListener('preview', async (e) => {
  try {
    setStatus('busy', `Preview: ${e.detail.gloss}`);
    const glb = await api.signGlb(e.detail.gloss, player.avatarRig);
    await player.ready;
    state.preview = e.detail.gloss;
    setStale(false);
    player.setHandPaths(null); // the document's paths are not the preview's
    const info = player.setAnimation(readAnimationGlb(glb));
    timeline.setRows(info.rows, info.duration);
    timeline.setNonmanuals(info.nonmanuals);
    setStatus('ok', `Preview: ${e.detail.gloss} · ${info.duration.toFixed(2)} s (Play: back to your MMS)`);
    player.play();
  } catch (err) {
    setStatus('error', err.message);
  }
});

// ---- avatar picker: the built-in avatar, or the user's GLB (VRM 1.0, Mixamo), retargeted by the server ----
let avatarBlobUrl = null;
async function chooseAvatar(url, label) {
  setStatus('busy', `Loading avatar ${label}…`);
  try {
    await player.setAvatar(url || api.avatarUrl, { custom: Boolean(url) });
    state.avatar = url ? label : '';
    document.body.dataset.avatar = state.avatar;
    player.setCamera(player.cameraName);
    docShown = null;
    await refresh({ keepTime: true });
  } catch (err) {
    setStatus('error', err.message);
    $('avatar-choice').value = '';
    if (url) await player.setAvatar(api.avatarUrl, { custom: false }).catch(() => {});
    state.avatar = '';
  }
}
$('avatar-choice').addEventListener('change', () => {
  if ($('avatar-choice').value === 'file') $('avatar-input').click();
  else chooseAvatar(null, 'built-in');
});
$('avatar-input').addEventListener('change', () => {
  const file = $('avatar-input').files[0];
  if (!file) { $('avatar-choice').value = state.avatar ? 'file' : ''; return; }
  if (avatarBlobUrl) URL.revokeObjectURL(avatarBlobUrl);
  avatarBlobUrl = URL.createObjectURL(file);
  $('avatar-choice').options[1].textContent = `${file.name} (your avatar)`;
  chooseAvatar(avatarBlobUrl, file.name);
  $('avatar-input').value = '';
});
player.addEventListener('warning', (e) => toast(e.detail.warnings.join(' · ')));

// ---- opening files and examples ----
function openText(content, name) {
  baseName = String(name || 'mms').replace(/\.mms\.csv$|\.csv$/i, '') || 'mms';
  doc.setText(content, 'load');
  selectRow(-1);
}
async function loadExamples() {
  try {
    const res = await fetch('./examples/index.json');
    const list = await res.json();
    const select = $('examples');
    for (const ex of list) select.append(el('option', { value: ex.file, text: ex.name }));
  } catch {
    toast('Examples list unavailable');
  }
}
$('examples').addEventListener('change', async (e) => {
  const file = e.target.value;
  if (!file) return;
  const res = await fetch(`./examples/${encodeURIComponent(file)}`);
  openText(await res.text(), file);
  e.target.value = '';
});
$('open-file').addEventListener('click', () => $('file-input').click());
$('file-input').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (f) openText(await f.text(), f.name);
  e.target.value = '';
});
window.addEventListener('dragover', (e) => { e.preventDefault(); document.body.classList.add('dragging'); });
window.addEventListener('dragleave', (e) => { if (!e.relatedTarget) document.body.classList.remove('dragging'); });
window.addEventListener('drop', async (e) => {
  e.preventDefault();
  document.body.classList.remove('dragging');
  const f = e.dataTransfer?.files?.[0];
  if (f) openText(await f.text(), f.name);
});

// ---- downloads ----
for (const b of document.querySelectorAll('[data-download]')) {
  b.addEventListener('click', async () => {
    if (!state.valid) { toast('Fix the errors first'); return; }
    b.disabled = true;
    try {
      await downloadRealization(api, doc.text, b.dataset.download, realizeParams(), baseName);
    } catch (err) {
      toast(err.message);
    } finally { b.disabled = false; }
  });
}
$('download-mp4').addEventListener('click', async () => {
  if (!state.valid) { toast('Fix the errors first'); return; }
  await openVideoDialog(api, {
    mms: doc.text, params: { ...realizeParams(), camera: player.cameraName }, duration: player.duration,
    download: async (url) => saveBlob(await (await fetch(url)).blob(), `${baseName}.mp4`),
  });
});

for (const id of ['opt-mode', 'opt-noinfl', 'opt-ignoredur', 'opt-mirror']) $(id).addEventListener('change', () => refresh({ keepTime: false }));

// ---- sharing: a link with the MMS in its fragment, and the widget's embed code ----
$('share').addEventListener('click', async () => {
  if (!doc.text.trim()) { toast('Nothing to share yet'); return; }
  try {
    await openShareDialog(doc.text, { onCopied: () => toast('Copied') });
  } catch (err) {
    toast(`Cannot make a link: ${err.message}`);
  }
});

// ---- start: #mms=<deflated base64url> opens a shared MMS; ?example=<file> an example; otherwise the
// last MMS of this browser comes back ----
const STORE_KEY = 'mms-player.editor.mms';
const saveSoon = debounce(() => {
  try { localStorage.setItem(STORE_KEY, JSON.stringify({ text: doc.text, name: baseName })); } catch { /* private mode */ }
}, 500);
doc.addEventListener('change', saveSoon);

async function start() {
  const shared = fragmentMms(location.hash);
  if (shared) {
    try {
      openText(await decodeMms(shared), 'shared');
      return;
    } catch {
      toast('The link\'s MMS cannot be read (cut short?)');
    }
  }
  const wanted = new URLSearchParams(location.search).get('example');
  if (wanted && /^[\w.() -]+\.csv$/.test(wanted)) {
    const res = await fetch(`./examples/${encodeURIComponent(wanted)}`);
    if (res.ok) { openText(await res.text(), wanted); return; }
    toast(`No example named ${wanted}`);
  }
  let saved = null;
  try { saved = JSON.parse(localStorage.getItem(STORE_KEY) || 'null'); } catch { saved = null; }
  if (saved?.text) openText(saved.text, saved.name);
}

loadExamples();
dictionary.load();
setStatus('idle', 'Type or paste an MMS, or open an example.');
start();
player.ready.catch((err) => setStatus('error', err.message));
