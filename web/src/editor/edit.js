// One request per edit: POST /api/edit answers the animation GLB with the check's warnings (and the
// hand paths when asked) in the GLB's root extras, or 400 {errors, warnings} for an MMS with errors.
// Requests are coalesced: one in flight at a time, and an edit made meanwhile is sent when it returns
// (the latest edit wins, the server never queues a drag's worth of stale work).
import { ApiError } from '../player/index.js';
import { parseGlb } from '../player/glb.js';
import { readHandPaths } from '../player/handpaths.js';

function query(params) {
  const entries = Object.entries(params).filter(([, v]) => v !== undefined && v !== null && v !== '' && v !== false);
  return entries.length ? `?${new URLSearchParams(entries.map(([k, v]) => [k, v === true ? '1' : String(v)]))}` : '';
}

/**
 * -> {ok: true, glb, gltf, warnings, handPaths, avatarWarnings, rowExtras} or {ok: false, errors,
 * warnings}. gltf: the GLB split once (parseGlb), for readAnimationGlb; handPaths: a Map (readHandPaths)
 * or null.
 * Network failures and server errors other than a bad MMS throw ApiError.
 */
export async function requestEdit(api, mms, params, { rig = null, paths = false } = {}) {
  const url = api.url(`/api/edit${query({ ...params, paths })}`);
  let init;
  if (rig) {
    const form = new FormData();
    form.append('file', new Blob([mms], { type: 'text/csv' }), 'mms.csv');
    form.append('rig', new Blob([rig], { type: 'application/json' }), 'rig.json');
    init = { method: 'POST', body: form };
  } else {
    init = { method: 'POST', body: mms, headers: { 'Content-Type': 'text/csv; charset=utf-8' } };
  }
  let res;
  try {
    res = await fetch(url, init);
  } catch (err) {
    throw new ApiError(`cannot reach the server: ${err.message}`);
  }
  if (!res.ok) {
    let body = {};
    try { body = await res.json(); } catch { body = {}; }
    const errors = Array.isArray(body.errors) ? body.errors : [{ message: `${res.status} ${res.statusText}` }];
    if (res.status === 400) return { ok: false, errors, warnings: body.warnings || [] };
    throw new ApiError(errors[0]?.message || res.statusText, errors, res.status);
  }
  const glb = await res.arrayBuffer();
  const gltf = parseGlb(glb);
  const { json } = gltf;
  const extras = json.extras || {};
  let avatarWarnings = [];
  try { avatarWarnings = JSON.parse(res.headers.get('X-MMS-Avatar') || '{}').warnings || []; } catch { avatarWarnings = []; }
  return { ok: true, glb, gltf, warnings: extras.warnings || [], handPaths: readHandPaths(gltf),
    avatarWarnings, rowExtras: json.animations?.[0]?.extras?.rows || [] };
}

/** animations[0].extras.rows of a GLB (the fields the player's reader does not keep, e.g. `arms`). */
export function rowExtras(glb) {
  try {
    return parseGlb(glb).json.animations?.[0]?.extras?.rows || [];
  } catch {
    return [];
  }
}

/** Runs `task(args)` with at most one call in flight; calls made meanwhile collapse into one, run after. */
export function coalesce(task, merge = (a, b) => b) {
  let running = null;
  let queued = null;
  const run = async (args) => {
    if (running) {
      queued = queued ? merge(queued, args) : args;
      return running;
    }
    running = (async () => {
      try { await task(args); } finally { running = null; }
      if (queued) { const next = queued; queued = null; await run(next); }
    })();
    return running;
  };
  return run;
}
