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

/** Runs a video job, reporting progress (0..1) through onProgress; resolves with the file URL. */
export async function renderVideo(api, mms, params, onProgress) {
  const { id } = await api.startVideo(mms, params);
  if (id === undefined || id === null) throw new Error('the server did not return a video job id');
  await waitForJob(api, id, onProgress);
  return api.videoFileUrl(id);
}

/** Progress from the job's server-sent events; polling GET /api/video/<id> when SSE is unavailable. */
function waitForJob(api, id, onProgress) {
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
      const p = Number(status.progress);
      if (Number.isFinite(p)) onProgress(p);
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
