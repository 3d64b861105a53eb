// <mms-player>: an embeddable, media-element-like sign-language player (one ES module, three bundled).
//   <script type="module" src="https://host/mms-player.js"></script>
//   <mms-player src="hello.mms.csv" controls autoplay loop speed="1" camera="front"></mms-player>
//   <mms-player src="hello.mms.csv" avatar="my-avatar.vrm"></mms-player>   (a VRM 1.0 or Mixamo GLB)
// The renderer (a WebGL context) exists only while the element is in the document.
// Made by HTML or by `document.createElement('mms-player')` (frameworks): properties and attributes
// may be set before it is inserted; it loads when connected. Media-element rules (docs/web.md):
// play() returns a Promise; currentTime set before `ready` is kept; `ready` fires once per source;
// playbackRate outside [0.25, 2] throws a NotSupportedError (the `speed` attribute is clamped).
import {
  avatarRig, loadAvatarGltf, MAX_RATE, MIN_RATE, MmsApi, MmsPlayer, readAnimationGlb,
} from '../player/index.js';
import { WIDGET_CSS } from './widget-css.js';

const DEFAULT_SERVER = new URL(import.meta.url).origin;
const FORWARDED = ['play', 'pause', 'ended', 'glossstart', 'glossend', 'warning'];
const MAX_LIVE = 8; // renderers per page; browsers drop the oldest WebGL context beyond about 16
// Properties a framework may set on the element before its class is defined (they would shadow the
// class's accessors): re-applied through the accessors when connected.
const PROPERTIES = ['mms', 'src', 'avatar', 'loop', 'playbackRate', 'currentTime', 'captions'];

/** Elements of this page that own a renderer, oldest first. */
const live = new Set();

/** Frees renderers of off-screen, paused players (least recently seen first) beyond MAX_LIVE. */
function evictIdle(keep) {
  const idle = [...live].filter((w) => w !== keep && w._visible === false && w.paused)
    .sort((a, b) => (a._lastSeen || 0) - (b._lastSeen || 0));
  while (live.size > MAX_LIVE && idle.length) idle.shift()._releasePlayer();
}

export class MmsPlayerElement extends HTMLElement {
  static get observedAttributes() {
    return ['mms', 'src', 'server', 'avatar', 'loop', 'speed', 'controls', 'camera', 'nocaption'];
  }

  /** The playback rates the player supports (playbackRate outside them throws NotSupportedError). */
  static get MIN_PLAYBACK_RATE() { return MIN_RATE; }
  static get MAX_PLAYBACK_RATE() { return MAX_RATE; }

  // The constructor touches no attribute and no child of the element (custom element rules: an element
  // made by createElement must have none); only its shadow root.
  constructor() {
    super();
    this._root = this.attachShadow({ mode: 'open' });
    const style = document.createElement('style');
    style.textContent = WIDGET_CSS;
    this._view = document.createElement('div');
    this._view.className = 'view';
    this._view.setAttribute('part', 'view');
    this._controls = this._buildControls();
    this._loading = this._buildLoading();
    this._error = document.createElement('div');
    this._error.className = 'error';
    this._error.setAttribute('part', 'error');
    this._error.hidden = true;
    this._error.setAttribute('role', 'alert');
    this._root.append(style, this._view, this._loading, this._controls, this._error);
    this._player = null;
    this._animation = null; // parsed animation kept across removal/re-insertion
    this._announced = null; // the animation `ready` was fired for (once per source)
    this._time = 0;
    this._timeSet = false; // currentTime was set before the animation arrived: keep it
    this._loadSeq = 0;
    this._wantPlay = false;
    this._pendingPlays = []; // play() promises waiting for the animation and the avatar
    this.addEventListener('keydown', (e) => this._onKey(e));
  }

  // ---- lifecycle ----

  connectedCallback() {
    for (const prop of PROPERTIES) this._upgradeProperty(prop);
    if (!this.hasAttribute('tabindex')) this.tabIndex = 0;
    if (!this.hasAttribute('role')) this.setAttribute('role', 'application');
    if (!this.hasAttribute('aria-label')) this.setAttribute('aria-label', 'sign language player');
    this._controls.hidden = !this.hasAttribute('controls');
    this._visibility = new IntersectionObserver(([entry]) => this._onVisibility(entry.isIntersecting));
    this._visibility.observe(this);
    this._started = true;
    if (!this._animation) this._load(); // the realize request goes out before the renderer is made
    this._ensurePlayer({ announce: true });
    this._syncLoading();
  }

  _upgradeProperty(prop) {
    if (!Object.prototype.hasOwnProperty.call(this, prop)) return;
    const value = this[prop];
    delete this[prop];
    this[prop] = value;
  }

  disconnectedCallback() {
    this._visibility?.disconnect();
    this._releasePlayer();
  }

  attributeChangedCallback(name, oldValue, value) {
    if (oldValue === value) return;
    if (name === 'mms' || name === 'src' || name === 'server' || name === 'avatar') {
      this._animation = null; // a new source: as a media element, paused until it plays again
      this._announced = null;
      if (this._bound) { this._player.pause(); this._bound = false; }
      if (name === 'avatar' && this._player) { // a new player for the new avatar
        this._releasePlayer();
        this._ensurePlayer({ announce: false });
      }
      if (this._started && this.isConnected) this._load(); // before the first connect, connect loads
    } else if (this._player) this._applyAttributes();
    if (name === 'controls') this._controls.hidden = !this.hasAttribute('controls');
  }

  /** The spinner shows while the avatar or the animation is on its way (aria-busy on the element). */
  _syncLoading() {
    const waiting = this.isConnected && !this._failed
      && (this._loadingAnimation || !this._player || !this._avatarReady || (this._animation && !this._bound));
    this._loading.hidden = !waiting;
    if (this.isConnected) this.setAttribute('aria-busy', waiting ? 'true' : 'false');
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
    if (this._animation) this._apply(this._animation, { announce }).catch((err) => this._fail([{ message: err.message }]));
  }

  /** Frees the renderer (and its WebGL context); time, animation and play state are kept. */
  _releasePlayer() {
    live.delete(this);
    if (!this._player) return;
    if (this._bound) this._time = this._player.currentTime;
    this._wantPlay = this._wantPlay || !this._player.paused;
    this._player.dispose();
    this._player = null;
    this._bound = false;
    this._avatarReady = false;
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
    const player = this._player;
    player.ready.then(() => {
      if (player !== this._player) return;
      this._avatarReady = true;
      this._syncLoading();
    }, (err) => this._fail([{ message: err.message }]));
    player.suspended = this._visible === false;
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
    p.playbackRate = this.playbackRate;
    p.captionVisible = !this.hasAttribute('nocaption');
    const cam = this.getAttribute('camera');
    if (cam && cam !== p.cameraName) p.ready.then(() => { p.setCamera(cam); p.render(); });
  }

  // ---- loading ----

  async _load() {
    const seq = ++this._loadSeq;
    const api = this._api();
    let mms = this.getAttribute('mms');
    this._failed = false;
    this._loadingAnimation = true;
    this._syncLoading();
    try {
      if (mms === null) {
        const src = this.getAttribute('src');
        if (!src) { this._loadingAnimation = false; this._syncLoading(); return; }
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
      if (!this._timeSet) this._time = 0; // a new source starts at 0 unless currentTime was set for it
      this._error.hidden = true;
      this._loadingAnimation = false;
      const autoplay = this.hasAttribute('autoplay') && !window.matchMedia?.('(prefers-reduced-motion: reduce)').matches;
      this._wantPlay = this._wantPlay || autoplay;
      if (this._player) await this._apply(this._animation, { announce: true });
      else this._announce();
    } catch (err) {
      if (seq === this._loadSeq) {
        this._loadingAnimation = false;
        this._fail(err.errors?.length ? err.errors : [{ message: err.message }]);
      }
    }
  }

  async _apply(animation, { announce }) {
    const p = this._player;
    await p.ready;
    if (p !== this._player || animation !== this._animation) return;
    p.setAnimation(animation, { avatarWarnings: this._avatarWarnings || [], time: this._time }); // one frame
    this._time = p.currentTime;
    this._timeSet = false;
    this._bound = true;
    this._syncTime();
    this._syncLoading();
    if (announce) this._announce();
    if (this._wantPlay) {
      this._wantPlay = false;
      p.play();
    }
    this._settlePlays(null);
  }

  /** `ready` {duration, rows}: once per source (not again when the element is moved or re-inserted). */
  _announce() {
    if (this._announced === this._animation) return;
    this._announced = this._animation;
    this.dispatchEvent(new CustomEvent('ready', { detail: { duration: this.duration, rows: this.glosses } }));
  }

  /** Resolves (error null) or rejects the play() promises waiting. */
  _settlePlays(error) {
    const waiting = this._pendingPlays;
    this._pendingPlays = [];
    for (const { resolve, reject } of waiting) {
      if (error) reject(error);
      else resolve();
    }
  }

  _fail(errors) {
    this._failed = true;
    this._syncLoading();
    this._wantPlay = false;
    const text = errors.map((e) => e.message).join('\n');
    this._settlePlays(new DOMException(`the sign language animation could not be loaded: ${text}`, 'NotSupportedError'));
    if (!this._error.hidden && this._lastFailure === text) return; // the same failure seen twice (load + ready)
    this._lastFailure = text;
    this._error.replaceChildren(...errors.map((e) => {
      const item = document.createElement('div');
      item.className = 'error-item';
      const where = e.row ? `row ${e.row}${e.column ? `, column ${e.column}` : ''}: ` : '';
      item.append(where + (e.message || 'error'));
      if (e.hint) { // what to do about it, as the server says
        const hint = document.createElement('div');
        hint.className = 'hint';
        hint.textContent = e.hint;
        item.append(hint);
      }
      return item;
    }));
    this._error.hidden = false;
    this.dispatchEvent(new CustomEvent('error', { detail: { errors } }));
  }

  // ---- media-element-like API ----

  /** Starts playback; like HTMLMediaElement.play(), a Promise: resolved once playing (after the
   * animation and the avatar arrived), rejected with NotSupportedError when they cannot be loaded and
   * with AbortError when pause() comes first. */
  play() {
    if (this._failed) return Promise.reject(new DOMException(this._lastFailure || 'no animation', 'NotSupportedError'));
    if (this._player?.action && this._bound) {
      this._player.play();
      return Promise.resolve();
    }
    this._wantPlay = true;
    const promise = new Promise((resolve, reject) => this._pendingPlays.push({ resolve, reject }));
    this._ensurePlayer({ announce: false });
    return promise;
  }

  pause() {
    this._wantPlay = false;
    this._settlePlays(new DOMException('The play() request was interrupted by a call to pause().', 'AbortError'));
    this._player?.pause();
  }
  get paused() { return this._player && this._bound ? this._player.paused : !this._wantPlay; }
  /** Seconds. Set before the animation is there, it is kept and applied (clamped) when it comes. */
  get currentTime() { return this._player && this._bound ? this._player.currentTime : this._time; }
  set currentTime(t) {
    const v = Math.max(Number(t) || 0, 0);
    if (this._player?.action && this._bound) this._time = this._player.seek(v);
    else if (this._animation) this._time = Math.min(v, this.duration);
    else { this._time = v; this._timeSet = true; }
  }
  get duration() { return this._animation ? this._animation.duration : NaN; }
  /** 0 nothing yet, 1 the animation is known (duration, glosses), 4 it can play on this page now. */
  get readyState() { return !this._animation ? 0 : (this._player && this._bound ? 4 : 1); }
  /** The rate; the `speed` attribute, clamped to [MIN_PLAYBACK_RATE, MAX_PLAYBACK_RATE] (1 if not a number). */
  get playbackRate() {
    const v = Number(this.getAttribute('speed') ?? 1);
    return Number.isFinite(v) ? Math.min(MAX_RATE, Math.max(MIN_RATE, v)) : 1;
  }
  /** As HTMLMediaElement: a rate that is not finite is a TypeError, one the player cannot play a
   * NotSupportedError (nothing changes); else it becomes the `speed` attribute. */
  set playbackRate(r) {
    const v = Number(r);
    if (!Number.isFinite(v)) throw new TypeError(`The provided playback rate (${r}) is non-finite.`);
    if (v < MIN_RATE || v > MAX_RATE) {
      throw new DOMException(`The provided playback rate (${v}) is not in the supported playback range `
        + `[${MIN_RATE}, ${MAX_RATE}].`, 'NotSupportedError');
    }
    this.setAttribute('speed', String(v));
  }
  get loop() { return this.hasAttribute('loop'); }
  set loop(on) { this.toggleAttribute('loop', !!on); }
  /** Whether the caption (the current gloss over the view) shows; off with the `nocaption` attribute. */
  get captions() { return !this.hasAttribute('nocaption'); }
  set captions(on) { this.toggleAttribute('nocaption', !on); }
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
    this._btn.addEventListener('click', () => this._toggle());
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
    bar.append(this._btn, this._scrub, this._clock);
    return bar;
  }

  _buildLoading() {
    const box = document.createElement('div');
    box.className = 'loading';
    box.setAttribute('part', 'loading');
    box.setAttribute('role', 'progressbar');
    box.setAttribute('aria-label', 'loading the sign language player');
    const spinner = document.createElement('div');
    spinner.className = 'spinner';
    const label = document.createElement('div');
    label.className = 'loading-label';
    label.textContent = 'Loading…';
    box.append(spinner, label);
    box.hidden = true;
    return box;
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

  _toggle() {
    if (this.paused) this.play().catch(() => {}); // a failure shows in the error overlay
    else this.pause();
  }

  _onKey(e) {
    if (!this._player || e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.key === ' ' || e.key === 'k' || e.key === 'K') this._toggle();
    else if (e.key === 'ArrowRight') this._player.seek(this._player.currentTime + 1);
    else if (e.key === 'ArrowLeft') this._player.seek(this._player.currentTime - 1);
    else return;
    e.preventDefault();
  }
}

if (!customElements.get('mms-player')) customElements.define('mms-player', MmsPlayerElement);
