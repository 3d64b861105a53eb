// Downloads: GLB, BVH and upstream JSON straight from /api/realize; MP4 through a video job.

export function saveBlob(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}

const EXT = { glb: 'glb', bvh: 'bvh', json: 'json' };

export async function downloadRealization(api, mms, format, params, baseName) {
  const blob = await api.realizeBlob(mms, format, params);
  saveBlob(blob, `${baseName}.${EXT[format]}`);
}

/**
 * Runs a video job, reporting each status (progress 0..1, frames_done, ...) through onStatus;
 * onStart(id) is told the job id (to cancel it). Resolves with the file URL.
 */
export async function renderVideo(api, mms, params, onStatus, onStart = () => {}) {
  const { id } = await api.startVideo(mms, params);
  if (id === undefined || id === null) throw new Error('the server did not return a video job id');
  onStart(id);
  await waitForJob(api, id, onStatus);
  return api.videoFileUrl(id);
}

export const VIDEO_SIZES = [[540, 960], [720, 1280], [1080, 1920], [1280, 720], [1920, 1080]];
export const VIDEO_FPS = [24, 25, 30, 50, 60];
const RATE_KEY = 'mms-player.editor.video-rate'; // the last export's measured pixels per second

/** Seconds an export of `frames` frames at w x h should take, from the last measured rate (or null). */
export function estimateSeconds(frames, w, h, rate) {
  return rate > 0 ? (frames * w * h) / rate : null;
}

function loadRate() {
  try { return Number(localStorage.getItem(RATE_KEY)) || 0; } catch { return 0; }
}

function saveRate(rate) {
  try { localStorage.setItem(RATE_KEY, String(rate)); } catch { /* private mode */ }
}

export function formatSeconds(s) {
  if (!Number.isFinite(s)) return '?';
  if (s < 60) return `${Math.max(1, Math.round(s))} s`;
  return `${Math.floor(s / 60)} min ${String(Math.round(s % 60)).padStart(2, '0')} s`;
}

/**
 * The MP4 dialog: size, fps, subtitles, an ETA (from the rate the last export measured, then from
 * this one's frames per second), start and cancel. Resolves when it closes; `download(url)` saves the file.
 */
export function openVideoDialog(api, { mms, params, duration, download }) {
  const dlg = document.createElement('dialog');
  dlg.className = 'video-dialog';
  dlg.innerHTML = `
    <form method="dialog">
      <h2>Export MP4</h2>
      <label>Size <select name="size">${VIDEO_SIZES.map(([w, h]) => `<option value="${w}x${h}"${w === 720 && h === 1280 ? ' selected' : ''}>${w} × ${h}</option>`).join('')}</select></label>
      <label>Frames per second <select name="fps">${VIDEO_FPS.map((f) => `<option${f === 30 ? ' selected' : ''}>${f}</option>`).join('')}</select></label>
      <label class="check"><input type="checkbox" name="subtitles" checked> Subtitles (the gloss, burned in)</label>
      <p class="eta" aria-live="polite"></p>
      <progress max="1" value="0" hidden></progress>
      <div class="actions">
        <button type="button" class="btn" data-act="cancel">Close</button>
        <button type="button" class="btn primary" data-act="start">Export</button>
      </div>
    </form>`;
  document.body.appendChild(dlg);
  const form = dlg.querySelector('form');
  const eta = dlg.querySelector('.eta');
  const bar = dlg.querySelector('progress');
  const startBtn = dlg.querySelector('[data-act="start"]');
  const cancelBtn = dlg.querySelector('[data-act="cancel"]');
  const choice = () => {
    const [w, h] = form.size.value.split('x').map(Number);
    return { w, h, fps: Number(form.fps.value), subtitles: form.subtitles.checked };
  };
  const frames = () => Math.max(1, Math.ceil(duration * choice().fps - 1e-6));
  const showEstimate = () => {
    const { w, h } = choice();
    const s = estimateSeconds(frames(), w, h, loadRate());
    eta.textContent = s === null
      ? `${frames()} frames; the time is measured on the first export.`
      : `${frames()} frames, about ${formatSeconds(s)} (measured on the last export).`;
  };
  form.addEventListener('change', showEstimate);
  showEstimate();

  let jobId = null;
  let running = false;
  return new Promise((resolve) => {
    const close = () => { dlg.close(); dlg.remove(); resolve(); };
    cancelBtn.addEventListener('click', async () => {
      if (!running) { close(); return; }
      cancelBtn.disabled = true;
      eta.textContent = 'Cancelling…';
      if (jobId) await fetch(api.url(`/api/video/${encodeURIComponent(jobId)}`), { method: 'DELETE' }).catch(() => {});
    });
    dlg.addEventListener('cancel', (e) => { if (running) e.preventDefault(); });
    startBtn.addEventListener('click', async () => {
      const { w, h, fps, subtitles } = choice();
      running = true;
      startBtn.disabled = true;
      for (const el of form.querySelectorAll('select, input')) el.disabled = true;
      cancelBtn.textContent = 'Cancel';
      bar.hidden = false;
      eta.textContent = 'Starting…';
      let first = null; // [time, frames] when rendering began: fps is measured from there
      try {
        const url = await renderVideo(api, mms, { ...params, 'res-x': w, 'res-y': h, fps, subtitles }, (st) => {
          bar.value = Number(st.progress) || 0;
          const done = Number(st.frames_done) || 0;
          const total = Number(st.frames_total) || frames();
          if (st.state !== 'running') { eta.textContent = st.state === 'queued' ? 'Waiting for a free renderer…' : ''; return; }
          const now = performance.now() / 1000;
          if (first === null || done < first[1]) first = [now, done];
          const rate = (done - first[1]) / Math.max(1e-3, now - first[0]);
          eta.textContent = rate > 0
            ? `Frame ${done} of ${total} · ${rate.toFixed(1)} fps · about ${formatSeconds((total - done) / rate)} left`
            : `Frame ${done} of ${total}…`;
          if (rate > 0) saveRate(rate * w * h);
        }, (id) => { jobId = id; });
        eta.textContent = 'Downloading…';
        await download(url);
        close();
      } catch (err) {
        running = false;
        eta.textContent = err.message === 'cancelled' ? 'Cancelled.' : `Export failed: ${err.message}`;
        bar.hidden = true;
        cancelBtn.disabled = false;
        cancelBtn.textContent = 'Close';
      }
    });
    dlg.showModal();
  });
}

/** Progress from the job's server-sent events; polling GET /api/video/<id> when SSE is unavailable. */
function waitForJob(api, id, onStatus) {
  return new Promise((resolve, reject) => {
    let finished = false;
    let polling = false;
    let source = null;
    const finish = (err) => {
      if (finished) return;
      finished = true;
      source?.close();
      if (err) reject(err); else resolve();
    };
    // A job status (GET /api/video/<id>, or an event's data): state queued | running | done | failed | cancelled.
    const settle = (status) => {
      onStatus(status);
      if (status.state === 'done') finish();
      else if (status.state === 'failed' || status.state === 'cancelled') finish(new Error(status.error || 'video export failed'));
    };
    const poll = async () => {
      if (polling || finished) return;
      polling = true;
      while (!finished) {
        try { settle(await api.videoStatus(id)); } catch (err) { finish(err); }
        if (!finished) await new Promise((r) => setTimeout(r, 600));
      }
    };
    if (typeof EventSource === 'function') {
      source = new EventSource(api.videoEventsUrl(id));
      // The server names each event after the job's state: progress, then done / failed / cancelled.
      for (const type of ['progress', 'done', 'failed', 'cancelled']) source.addEventListener(type, (e) => settle(JSON.parse(e.data)));
      source.onerror = () => { source.close(); poll(); };
    } else poll();
  });
}
