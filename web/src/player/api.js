// Client for the server's HTTP API (docs/api.md). Errors come back as ApiError with the server's
// diagnostics in .errors (each {row, column, line, message, hint, ...}).

export class ApiError extends Error {
  constructor(message, errors = [], status = 0) {
    super(message);
    this.errors = errors;
    this.status = status;
  }
}

export class MmsApi {
  /** base: the server's origin or base URL ('' = this page's origin). */
  constructor(base = '') {
    this.base = String(base || '').replace(/\/+$/, '');
  }

  url(path) { return `${this.base}${path}`; }

  get avatarUrl() { return this.url('/assets/avatar.glb'); }

  async _fetch(path, init = {}) {
    let res;
    try {
      res = await fetch(this.url(path), init);
    } catch (err) {
      throw new ApiError(`cannot reach the server at ${this.base || location.origin}: ${err.message}`);
    }
    if (!res.ok) {
      let errors = [];
      try {
        const body = await res.json();
        errors = Array.isArray(body.errors) ? body.errors : [{ message: body.error || body.message || res.statusText }];
      } catch {
        errors = [{ message: `${res.status} ${res.statusText}` }];
      }
      const first = errors[0]?.message || res.statusText;
      throw new ApiError(first, errors, res.status);
    }
    return res;
  }

  // text/plain (the server reads it as the MMS, docs/api.md) is CORS-safelisted: a widget on another
  // origin posts without a preflight round trip first.
  _post(path, mms, signal) {
    return this._fetch(path, { method: 'POST', body: mms, headers: { 'Content-Type': 'text/plain; charset=utf-8' }, signal });
  }

  /** POST /api/check: {rows, duration, errors, warnings} (errors are values here, not exceptions). */
  async check(mms, params = {}, signal) {
    try {
      const res = await this._post(`/api/check${query(params)}`, mms, signal);
      return await res.json();
    } catch (err) {
      if (err instanceof ApiError && err.errors.length && err.status >= 400 && err.status < 500) {
        return { rows: [], duration: 0, errors: err.errors, warnings: [] };
      }
      throw err;
    }
  }

  /** POST /api/realize?format=...: an ArrayBuffer (glb), parsed JSON (json, paths) or text (bvh, gltf). */
  async realize(mms, format = 'glb', params = {}, signal) {
    const res = await this._post(`/api/realize${query({ ...params, format })}`, mms, signal);
    if (format === 'glb') return res.arrayBuffer();
    if (format === 'json' || format === 'paths') return res.json();
    return res.text();
  }

  /**
   * POST /api/realize?format=glb, for the built-in avatar or (rig: avatarRig(gltf) of a user's
   * avatar) retargeted onto that avatar: {glb: ArrayBuffer, avatarWarnings: [text]}.
   */
  async realizeGlb(mms, params = {}, rig = null, signal) {
    if (!rig) return { glb: await this.realize(mms, 'glb', params, signal), avatarWarnings: [] };
    const form = new FormData();
    form.append('file', new Blob([mms], { type: 'text/csv' }), 'mms.csv');
    form.append('rig', new Blob([rig], { type: 'application/json' }), 'rig.json');
    const res = await this._fetch(`/api/realize${query({ ...params, format: 'glb' })}`, { method: 'POST', body: form, signal });
    return { glb: await res.arrayBuffer(), avatarWarnings: avatarWarnings(res) };
  }

  /** The realisation as a Blob (for downloads). */
  async realizeBlob(mms, format, params = {}) {
    const res = await this._post(`/api/realize${query({ ...params, format })}`, mms);
    return res.blob();
  }

  async dictionary() {
    const res = await this._fetch('/api/dictionary');
    return res.json();
  }

  /** One sign alone as a GLB; on a user's avatar when `rig` (avatarRig) is given. */
  async signGlb(gloss, rig = null) {
    const path = `/api/dictionary/${encodeURIComponent(gloss)}?format=glb`;
    if (!rig) return (await this._fetch(path)).arrayBuffer();
    const form = new FormData();
    form.append('rig', new Blob([rig], { type: 'application/json' }), 'rig.json');
    return (await this._fetch(path, { method: 'POST', body: form })).arrayBuffer();
  }

  /** POST /api/video: the job's description ({id, ...}). */
  async startVideo(mms, params = {}) {
    const res = await this._post(`/api/video${query(params)}`, mms);
    return res.json();
  }

  async videoStatus(id) {
    const res = await this._fetch(`/api/video/${encodeURIComponent(id)}`);
    return res.json();
  }

  videoFileUrl(id) { return this.url(`/api/video/${encodeURIComponent(id)}/file`); }
  videoEventsUrl(id) { return this.url(`/api/video/${encodeURIComponent(id)}/events`); }
}

/** The X-MMS-Avatar header's warnings (what the avatar cannot show). */
function avatarWarnings(res) {
  try {
    return JSON.parse(res.headers.get('X-MMS-Avatar') || '{}').warnings || [];
  } catch {
    return [];
  }
}

function query(params) {
  const entries = Object.entries(params).filter(([, v]) => v !== undefined && v !== null && v !== '' && v !== false);
  if (!entries.length) return '';
  return `?${new URLSearchParams(entries.map(([k, v]) => [k, v === true ? '1' : String(v)]))}`;
}
