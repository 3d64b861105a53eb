// <mms-player>: an embeddable, media-element-like sign-language player (one ES module, three bundled).
//   <script type="module" src="https://host/mms-player.js"></script>
//   <mms-player src="hello.mms.csv" controls autoplay loop speed="1" camera="front"></mms-player>
//   <mms-player src="hello.mms.csv" avatar="my-avatar.vrm"></mms-player>   (a VRM 1.0 or Mixamo GLB)
// The renderer (a WebGL context) exists only while the element is in the document.
import { avatarRig, loadAvatarGltf, MmsApi, MmsPlayer, readAnimationGlb } from '../player/index.js';
import { WIDGET_CSS } from './widget-css.js';

const DEFAULT_SERVER = new URL(import.meta.url).origin;
const FORWARDED = ['play', 'pause', 'ended', 'glossstart', 'glossend', 'warning'];
const MAX_LIVE = 8; // renderers per page; browsers drop the oldest WebGL context beyond about 16

/** Elements of this page that own a renderer, oldest first. */
const live = new Set();

/** Frees renderers of off-screen, paused players (least recently seen first) beyond MAX_LIVE. */
function evictIdle(keep) {
  const idle = [...live].filter((w) => w !== keep && w._visible === false && w.paused)
    .sort((a, b) => (a._lastSeen || 0) - (b._lastSeen || 0));
  while (live.size > MAX_LIVE && idle.length) idle.shift()._releasePlayer();
}

export class MmsPlayerElement extends HTMLElement {
  static get observedAttributes() { return ['mms', 'src', 'server', 'avatar', 'loop', 'speed', 'controls', 'camera']; }

  constructor() {
    super();
    this._root = this.attachShadow({ mode: 'open' });
    const style = document.createElement('style');
    style.textContent = WIDGET_CSS;
    this._view = document.createElement('div');
    this._view.className = 'view';
    this._view.setAttribute('part', 'view');
    this._controls = this._buildControls();
    this._root.append(style, this._view, this._controls);
    this._player = null;
    this._animation = null; // parsed animation kept across removal/re-insertion
    this._time = 0;
    this._loadSeq = 0;
    this._wantPlay = false;
    if (!this.hasAttribute('tabindex')) this.tabIndex = 0;
    this.setAttribute('role', 'application');
    this.addEventListener('keydown', (e) => this._onKey(e));
  }

  // ---- lifecycle ----

  connectedCallback() {
    if (!this.hasAttribute('aria-label')) this.setAttribute('aria-label', 'sign language player');
    this._controls.hidden = !this.hasAttribute('controls');
    this._visibility = new IntersectionObserver(([entry]) => this._onVisibility(entry.isIntersecting));
    this._visibility.observe(this);
    this._started = true;
    this._ensurePlayer({ announce: true });
    if (!this._animation) this._load();
  }

  disconnectedCallback() {
    this._visibility?.disconnect();
    this._releasePlayer();
  }

  attributeChangedCallback(name, oldValue, value) {
    if (oldValue === value) return;
    if (name === 'mms' || name === 'src' || name === 'server' || name === 'avatar') {
      this._animation = null;
      if (name === 'avatar' && this._player) { // a new player for the new avatar
        this._releasePlayer();
        this._ensurePlayer({ announce: false });
      }
      if (this._started && this.isConnected) this._load(); // before the first connect, connect loads
    } else if (this._player) this._applyAttributes();
    if (name === 'controls') this._controls.hidden = !this.hasAttribute('controls');
  }

  /** Visible again: draw (recreating the renderer if the pool took it); hidden: stop drawing. */
  _onVisibility(visible) {
    this._visible = visible;
    this._lastSeen = performance.now();
    if (visible) this._ensurePlayer({ announce: false });
    else if (live.size > MAX_LIVE && this.paused) { this._releasePlayer(); return; }
    if (this._player) {
      this._player.suspended = !visible;
      if (visible) this._player.render();
    }
  }

  /** A renderer for this element (at most MAX_LIVE per page: off-screen, paused ones give theirs up). */
  _ensurePlayer({ announce }) {
    if (this._player || !this.isConnected) return;
    this._createPlayer();
    live.add(this);
    evictIdle(this);
    if (this._animation) this._apply(this._animation, { keepTime: true, announce }).catch((err) => this._fail([{ message: err.message }]));
  }

  /** Frees the renderer (and its WebGL context); time, animation and play state are kept. */
  _releasePlayer() {
    live.delete(this);
    if (!this._player) return;
    this._time = this._player.currentTime;
    this._wantPlay = !this._player.paused;
    this._player.dispose();
    this._player = null;
  }

  _createPlayer() {
    const api = this._api();
    const custom = this._avatarUrl();
    this._player = new MmsPlayer(this._view, { api, avatarUrl: custom || api.avatarUrl, customAvatar: Boolean(custom),
      camera: this.getAttribute('camera') || 'front' });
    for (const type of FORWARDED) {
      this._player.addEventListener(type, (e) => {
        this.dispatchEvent(new CustomEvent(type, { detail: e.detail ?? null }));
        if (type === 'play' || type === 'pause' || type === 'ended') this._syncControls();
      });
    }
    this._player.addEventListener('timeupdate', (e) => {
      this._syncTime();
      this.dispatchEvent(new CustomEvent('timeupdate', { detail: e.detail }));
    });
    this._player.ready.catch((err) => this._fail([{ message: err.message }]));
    this._player.suspended = this._visible === false;
    this._applyAttributes();
  }

  _api() { return new MmsApi(this.getAttribute('server') || DEFAULT_SERVER); }

  /** The `avatar` attribute as an absolute URL (relative to the page), or null for the built-in one. */
  _avatarUrl() {
    const a = this.getAttribute('avatar');
    return a ? new URL(a, document.baseURI).href : null;
  }

  _applyAttributes() {
    const p = this._player;
    p.loop = this.hasAttribute('loop');
    p.playbackRate = this.hasAttribute('speed') ? Number(this.getAttribute('speed')) : 1;
    const cam = this.getAttribute('camera');
    if (cam && cam !== p.cameraName) p.ready.then(() => { p.setCamera(cam); p.render(); });
  }

  // ---- loading ----

  async _load() {
    const seq = ++this._loadSeq;
    const api = this._api();
    let mms = this.getAttribute('mms');
    try {
      if (mms === null) {
        const src = this.getAttribute('src');
        if (!src) return;
        const res = await fetch(new URL(src, document.baseURI));
        if (!res.ok) throw new Error(`could not fetch ${src}: ${res.status} ${res.statusText}`);
        mms = await res.text();
      }
      const avatar = this._avatarUrl();
      // a user's avatar: the server retargets onto its skeleton (the page sends its node tree)
      const rig = avatar ? avatarRig(await loadAvatarGltf(avatar)) : null;
      const { glb, avatarWarnings } = await api.realizeGlb(mms, {}, rig);
      if (seq !== this._loadSeq) return;
      this._animation = readAnimationGlb(glb);
      this._avatarWarnings = avatarWarnings;
      this._time = 0;
      this._error.hidden = true;
      const autoplay = this.hasAttribute('autoplay') && !window.matchMedia?.('(prefers-reduced-motion: reduce)').matches;
      this._wantPlay = this._wantPlay || autoplay;
      if (this._player) await this._apply(this._animation, { keepTime: false, announce: true });
      else this._announce();
    } catch (err) {
      if (seq === this._loadSeq) this._fail(err.errors?.length ? err.errors : [{ message: err.message }]);
    }
  }

  async _apply(animation, { keepTime, announce }) {
    const p = this._player;
    await p.ready;
    if (p !== this._player || animation !== this._animation) return;
    p.setAnimation(animation, { avatarWarnings: this._avatarWarnings || [] });
    p.seek(keepTime ? this._time : 0);
    this._syncTime();
    if (announce) this._announce();
    if (this._wantPlay) { this._wantPlay = false; p.play(); }
  }

  _announce() {
    this.dispatchEvent(new CustomEvent('ready', { detail: { duration: this.duration, rows: this.glosses } }));
  }

  _fail(errors) {
    const text = errors.map((e) => e.message).join('\n');
    if (!this._error.hidden && this._lastFailure === text) return; // the same failure seen twice (load + ready)
    this._lastFailure = text;
    this._error.textContent = errors.map((e) => (e.row ? `row ${e.row}: ` : '') + (e.message || 'error')).join('\n');
    this._error.hidden = false;
    this.dispatchEvent(new CustomEvent('error', { detail: { errors } }));
  }

  // ---- media-element-like API ----

  play() {
    if (this._player?.action) this._player.play();
    else { this._wantPlay = true; this._ensurePlayer({ announce: false }); }
  }

  pause() {
    this._wantPlay = false;
    this._player?.pause();
  }
  get paused() { return this._player ? this._player.paused : true; }
  get currentTime() { return this._player ? this._player.currentTime : this._time; }
  set currentTime(t) {
    if (this._player?.action) this._player.seek(t);
    else this._time = Math.min(Math.max(Number(t) || 0, 0), this.duration || 0);
  }
  get duration() { return this._animation ? this._animation.duration : NaN; }
  get playbackRate() { return this._player ? this._player.playbackRate : Number(this.getAttribute('speed') || 1); }
  set playbackRate(r) { this.setAttribute('speed', String(r)); }
  get loop() { return this.hasAttribute('loop'); }
  set loop(on) { this.toggleAttribute('loop', !!on); }
  get glosses() {
    const rows = this._player?.rows?.length ? this._player.rows : (this._animation?.rows || []);
    return rows.map((r) => ({ row: r.row, gloss: r.gloss, start: r.start, end: r.end }));
  }
  get mms() { return this.getAttribute('mms'); }
  set mms(text) { this.setAttribute('mms', text); }
  get src() { return this.getAttribute('src'); }
  set src(url) { this.setAttribute('src', url); }
  get avatar() { return this.getAttribute('avatar'); }
  set avatar(url) { if (url) this.setAttribute('avatar', url); else this.removeAttribute('avatar'); }
  /** What the avatar cannot show (no fingers, no face blendshapes...), as of the last load. */
  get warnings() { return this._player ? [...this._player.warnings] : []; }

  // ---- controls ----

  _buildControls() {
    const bar = document.createElement('div');
    bar.className = 'controls';
    bar.setAttribute('part', 'controls');
    this._btn = document.createElement('button');
    this._btn.className = 'play';
    this._btn.setAttribute('aria-label', 'play');
    this._btn.tabIndex = -1; // the element itself is the focus stop; space toggles
    this._btn.addEventListener('click', () => { if (this.paused) this.play(); else this.pause(); });
    this._scrub = document.createElement('input');
    this._scrub.type = 'range';
    this._scrub.min = '0';
    this._scrub.max = '1000';
    this._scrub.value = '0';
    this._scrub.tabIndex = -1;
    this._scrub.setAttribute('aria-label', 'position');
    this._scrub.addEventListener('input', () => {
      if (this._player) this._player.seek((Number(this._scrub.value) / 1000) * this._player.duration);
    });
    this._clock = document.createElement('span');
    this._clock.className = 'clock';
    this._error = document.createElement('div');
    this._error.className = 'error';
    this._error.hidden = true;
    this._error.setAttribute('role', 'alert');
    bar.append(this._btn, this._scrub, this._clock);
    queueMicrotask(() => this._root.append(this._error));
    return bar;
  }

  _syncControls() {
    this._btn.classList.toggle('playing', !this.paused);
    this._btn.setAttribute('aria-label', this.paused ? 'play' : 'pause');
  }

  _syncTime() {
    const p = this._player;
    if (!p) return;
    const d = p.duration || 0;
    this._scrub.value = String(d ? Math.round((p.currentTime / d) * 1000) : 0);
    this._clock.textContent = `${p.currentTime.toFixed(1)} / ${d.toFixed(1)} s`;
    this._syncControls();
  }

  _onKey(e) {
    if (!this._player || e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.key === ' ' || e.key === 'k' || e.key === 'K') { if (this.paused) this.play(); else this.pause(); }
    else if (e.key === 'ArrowRight') this._player.seek(this._player.currentTime + 1);
    else if (e.key === 'ArrowLeft') this._player.seek(this._player.currentTime - 1);
    else return;
    e.preventDefault();
  }
}

if (!customElements.get('mms-player')) customElements.define('mms-player', MmsPlayerElement);
