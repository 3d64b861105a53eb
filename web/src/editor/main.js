// The editor page: MMS text and table in sync, server diagnostics as you type, the realisation
// playing as soon as it is valid, timeline, dictionary, inflection tuning, downloads and keyboard.
import { ApiError, cameraLabel, isMainRow, MmsApi, MmsPlayer } from '../player/index.js';
import { debounce, diagText, el, formatTime } from './dom.js';
import { DictionaryPanel } from './dictionary.js';
import { MmsDocument } from './document.js';
import { downloadRealization, openVideoDialog, saveBlob } from './downloads.js';
import { installKeyboard } from './keyboard.js';
import { TableView } from './table.js';
import { TextView } from './textview.js';
import { Timeline } from './timeline.js';
import { TuningPanel } from './tuning.js';

const $ = (id) => document.getElementById(id);
const api = new MmsApi('');
const doc = new MmsDocument('');
const player = new MmsPlayer($('view'), { avatarUrl: api.avatarUrl });
const table = new TableView($('table-view'), doc);
const text = new TextView($('text-view'), doc);
const timeline = new Timeline($('timeline'));
const dictionary = new DictionaryPanel($('dictionary'), api);
const tuning = new TuningPanel($('tuning'), doc);
let baseName = 'mms';

// ---- state shared with tests and the benchmark ----
const state = { checks: 0, realized: 0, lastDiagnostics: [], valid: false, busy: false, seq: 0 };
window.mmsEditor = { player, doc, state, api, setText: (t) => doc.setText(t, 'load'), chooseAvatar };

// ---- options ----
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

// ---- check + realise pipeline (latest edit wins) ----
async function refresh({ keepTime = false } = {}) {
  const seq = ++state.seq;
  const mms = doc.text;
  if (!mms.trim()) {
    showDiagnostics([]);
    setStatus('idle', 'Type or paste an MMS, or open an example.');
    return;
  }
  setStatus('busy', 'Checking…');
  let result;
  try {
    result = await api.check(mms, planParams());
  } catch (err) {
    if (seq === state.seq) setStatus('error', err.message);
    return;
  }
  if (seq !== state.seq) return;
  state.checks++;
  const errors = result.errors || [];
  const diags = [...errors.map((d) => ({ severity: 'error', ...d })), ...(result.warnings || []).map((d) => ({ severity: 'warning', ...d }))];
  showDiagnostics(diags);
  state.valid = errors.length === 0;
  if (!state.valid) {
    setStatus('error', `${errors.length} error${errors.length === 1 ? '' : 's'}`);
    return;
  }
  setStatus('busy', 'Realising…');
  try {
    const { glb, avatarWarnings } = await api.realizeGlb(mms, realizeParams(), player.avatarRig);
    if (seq !== state.seq) return;
    const wasPlaying = !player.paused;
    const info = await player.loadGlb(glb, { keepTime, avatarWarnings });
    if (seq !== state.seq) return;
    state.realized++;
    timeline.setRows(info.rows, info.duration);
    timeline.setNonmanuals(info.nonmanuals);
    timeline.setTime(player.currentTime);
    const warn = diags.length - errors.length;
    setStatus('ok', `${info.rows.filter(isMainRow).length} rows · ${info.duration.toFixed(2)} s${warn ? ` · ${warn} warning${warn === 1 ? '' : 's'}` : ''}`);
    if (!keepTime || wasPlaying) player.play();
    if (player.handPathsVisible) loadPaths(seq);
    document.body.dataset.realized = String(state.realized);
  } catch (err) {
    if (seq !== state.seq) return;
    if (err instanceof ApiError && err.errors.length) showDiagnostics(err.errors.map((d) => ({ severity: 'error', ...d })));
    setStatus('error', err.message);
  }
}

async function loadPaths(seq = state.seq) {
  try {
    const data = await api.realize(doc.text, 'paths', realizeParams());
    if (seq === state.seq) player.setHandPaths(data);
  } catch (err) {
    toast(`Hand paths unavailable: ${err.message}`);
  }
}

const refreshSoon = debounce(() => refresh(), 300);
const retuneSoon = debounce(() => refresh({ keepTime: true }), 120);
doc.addEventListener('change', (e) => {
  const src = e.detail.source;
  if (src.startsWith('tuning')) { refreshSoon.cancel(); retuneSoon(); } else refreshSoon();
});

// ---- diagnostics + status ----
function showDiagnostics(diags) {
  state.lastDiagnostics = diags;
  table.setDiagnostics(diags);
  text.setDiagnostics(diags);
  $('diagnostics').replaceChildren(...diags.map((d) => el('li', { class: `diag ${d.severity || 'error'}`,
    onclick: () => { if (d.row) { switchTab('table'); table.focusCell(d.row, d.column); } } },
  el('span', { class: 'diag-sev', text: d.severity === 'warning' ? 'Warning' : 'Error' }),
  el('span', { class: 'diag-msg', text: diagText(d) }))));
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

// ---- tabs ----
function switchTab(name) {
  for (const b of document.querySelectorAll('[data-tab]')) b.classList.toggle('active', b.dataset.tab === name);
  for (const p of document.querySelectorAll('[data-panel]')) p.hidden = p.dataset.panel !== name;
}
for (const b of document.querySelectorAll('[data-tab]')) b.addEventListener('click', () => switchTab(b.dataset.tab));
function switchSide(name) {
  for (const b of document.querySelectorAll('[data-side]')) b.classList.toggle('active', b.dataset.side === name);
  for (const p of document.querySelectorAll('[data-sidepanel]')) p.hidden = p.dataset.sidepanel !== name;
}
for (const b of document.querySelectorAll('[data-side]')) b.addEventListener('click', () => switchSide(b.dataset.side));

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
playBtn.addEventListener('click', () => player.toggle());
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
  if (e.target.checked && state.valid) loadPaths();
});
for (const name of player.cameraPresets) {
  const b = el('button', { class: `seg${name === 'front' ? ' active' : ''}`, text: cameraLabel(name), dataset: { camera: name },
    onclick: () => {
      player.setCamera(name);
      for (const x of $('cameras').children) x.classList.toggle('active', x === b);
    } });
  $('cameras').append(b);
}
installKeyboard(player, () => {
  $('speed').value = String(player.playbackRate);
});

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
dictionary.addEventListener('preview', async (e) => {
  try {
    setStatus('busy', `Preview: ${e.detail.gloss}`);
    const glb = await api.signGlb(e.detail.gloss, player.avatarRig);
    state.seq++; // a pending realisation must not replace the preview
    const info = await player.loadGlb(glb);
    timeline.setRows(info.rows, info.duration);
    timeline.setNonmanuals(info.nonmanuals);
    setStatus('ok', `Preview: ${e.detail.gloss} · ${info.duration.toFixed(2)} s`);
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

for (const id of ['opt-mode', 'opt-noinfl', 'opt-ignoredur', 'opt-mirror']) $(id).addEventListener('change', () => refresh());

// ---- start: ?example=<file> opens an example; otherwise the last MMS of this browser comes back ----
const STORE_KEY = 'mms-player.editor.mms';
const saveSoon = debounce(() => {
  try { localStorage.setItem(STORE_KEY, JSON.stringify({ text: doc.text, name: baseName })); } catch { /* private mode */ }
}, 500);
doc.addEventListener('change', saveSoon);

async function start() {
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
