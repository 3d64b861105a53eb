// The player core shared by the editor, the widget and the render page: one avatar instance, one
// renderer, an AnimationMixer driven by `seek(t)` (a pure function of time) and a playback clock.
import {
  AnimationMixer, Color, LoopOnce, PerspectiveCamera, Scene, SkeletonHelper, Vector3, WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { bindAnimation, nodesByName, readAnimationGlb } from './animation.js';
import { avatarDocument, avatarRig, instantiateAvatar, loadAvatarGltf, measureAvatar } from './avatar.js';
import { CAMERA_PRESETS, presetView, restJoints } from './cameras.js';
import { Caption } from './caption.js';
import { HandPaths } from './handpaths.js';
import { rendererCanvas } from './gpu.js';
import { installStyles } from './styles.js';
import { BACKDROP_CSS, buildStage } from './stage.js';
import { warmUp } from './warmup.js';
import { crossings, rowsAt } from './rows.js';

export const MIN_RATE = 0.25;
export const MAX_RATE = 2;

/**
 * Events (EventTarget): ready, load {duration, rows}, play, pause, ended, timeupdate {time},
 * glossstart / glossend {row, gloss, start, end}, frame {time, ms}, warning {warnings} (what a user's
 * avatar cannot show: no fingers, no face blendshapes, ...).
 * options.customAvatar: the avatar is a user's (not the server's built-in one), so realisations are
 * retargeted onto its skeleton by the server (`avatarRig`).
 */
export class MmsPlayer extends EventTarget {
  constructor(container, options = {}) {
    super();
    this.options = { avatarUrl: '/assets/avatar.glb', customAvatar: false, orbit: true, caption: true,
      pixelRatio: null, preserveDrawingBuffer: false, camera: 'front', fov: 30, antialias: 'auto', ...options };
    // The avatar's download starts before the WebGL context exists (creating it takes a while in
    // software WebGL); errors are reported by _loadAvatar.
    loadAvatarGltf(this.options.avatarUrl).catch(() => {});
    this.avatarRig = null; // the custom avatar's node tree for the server (avatar.js avatarRig)
    this.warnings = [];
    this.container = container;
    this.duration = 0;
    this.rows = [];
    this.fps = 60;
    this.loop = false;
    this._rate = 1;
    this.direction = 1;
    this._time = 0;
    this._playing = false;
    this._disposed = false;
    this.suspended = false; // true: pose and events go on, drawing waits (e.g. scrolled out of view)
    this._dirty = true;
    // No frame before the stage's programs are made with the avatar's (the warm-up's frame is the first):
    // a frame of the empty stage alone made them at once, holding the page's script while the avatar's
    // first bytes waited (software WebGL); the canvas shows the backdrop in CSS until then.
    this._drawable = false;
    this._lastTick = null;
    this._seekedSinceTick = true;
    this.lastFrame = { updateMs: 0, renderMs: 0, totalMs: 0 };
    installStyles(container);
    container.classList.add('mmsp-host');
    if (getComputedStyle(container).position === 'static') container.style.position = 'relative'; // caption anchor

    // Multisampling is nearly free on a GPU; drawn by the CPU it costs ~28 % of each frame (SwiftShader,
    // the avatar in the editor), so 'auto' leaves it off there: frames on time before smooth edges.
    // The context attributes three.js asks for with these options (its renderer may take a context made
    // here; it always asks alpha: true, its `alpha` option being the clear alpha).
    const context = { preserveDrawingBuffer: Boolean(this.options.preserveDrawingBuffer),
      powerPreference: 'high-performance' };
    const attributes = { alpha: true, depth: true, stencil: false, premultipliedAlpha: true,
      failIfMajorPerformanceCaveat: false, ...context };
    const { canvas, antialias } = rendererCanvas(attributes, this.options.antialias);
    this.renderer = new WebGLRenderer({ ...context, canvas, antialias });
    this.renderer.setPixelRatio(this.options.pixelRatio || Math.min(window.devicePixelRatio || 1, 2));
    this.canvas = this.renderer.domElement;
    this.canvas.classList.add('mmsp-canvas');
    this.canvas.style.background = BACKDROP_CSS;
    container.appendChild(this.canvas);
    // Browsers cap live WebGL contexts per page and drop the oldest; three.js restores the context
    // when the browser gives it back, and the next frame is drawn again.
    this.canvas.addEventListener('webglcontextlost', (e) => { e.preventDefault(); this.contextLost = true; });
    this.canvas.addEventListener('webglcontextrestored', () => { this.contextLost = false; this._invalidate(); });
    this.scene = new Scene();
    buildStage(this.scene, this.renderer);
    this.camera = new PerspectiveCamera(this.options.fov, 1, 0.05, 50);
    this.cameraName = this.options.camera;
    if (this.options.orbit) {
      this.controls = new OrbitControls(this.camera, this.canvas);
      this.controls.enableDamping = false;
      this.controls.addEventListener('change', () => this._invalidate());
      this.controls.addEventListener('start', () => { this._autoFramed = false; });
    }
    this.caption = this.options.caption ? new Caption(container) : null;
    this.handPaths = new HandPaths(this.scene);

    this._resizeObserver = new ResizeObserver(() => this.resize());
    this._resizeObserver.observe(container);
    this.resize();
    this.ready = this._loadAvatar();
    this._raf = 0;
    this._schedule();
  }

  async _loadAvatar() {
    const { avatarUrl, customAvatar } = this.options;
    // Its programs and pipelines are made from the GLB's first chunk while the rest downloads (warmup.js).
    const warm = avatarDocument(avatarUrl)
      .then((json) => (json && !this._disposed ? warmUp(this.renderer, this.scene, this.camera, json) : null))
      .then((free) => {
        if (free) { this._drawable = true; this._dirty = false; } // its frame drew the stage as it is now
        return free;
      })
      .catch(() => null); // only time is lost: the avatar's first draw makes them
    let avatar;
    try {
      avatar = await instantiateAvatar(avatarUrl);
      if (this._disposed) return this;
      await warm;
      // Anything the stand-in did not make is compiled now, while the animation may still be on its
      // way (and in parallel where the browser can), not in the first frame; `ready` includes it.
      await this.renderer.compileAsync(avatar, this.camera, this.scene);
      performance.mark('mms-player:avatar-compiled');
    } finally {
      warm.then((free) => free?.());
    }
    if (this._disposed) return this;
    this.avatarRig = customAvatar ? avatarRig(await loadAvatarGltf(avatarUrl)) : null;
    if (this.avatar) { // a swap: the old instance goes (its geometry stays shared in the cache)
      this.scene.remove(this.avatar, this.skeletonHelper);
      this.mixer?.stopAllAction();
      this.action = null;
    }
    this.avatar = avatar;
    this.scene.add(this.avatar);
    this.avatar.updateMatrixWorld(true);
    this.nodes = nodesByName(this.avatar);
    this.avatarSize = measureAvatar(this.avatar);
    this.restJoints = restJoints(this.nodes);
    this.mixer = new AnimationMixer(this.avatar);
    this.skeletonHelper = new SkeletonHelper(this.avatar);
    this.skeletonHelper.visible = false;
    this.skeletonHelper.setColors(new Color('#ff2d75'), new Color('#ffb000'));
    this.scene.add(this.skeletonHelper);
    this.setCamera(this.cameraName);
    this._drawable = true;
    this._invalidate();
    this.dispatchEvent(new CustomEvent('ready'));
    return this;
  }

  // ---- animation ----

  /** Another avatar (a GLB URL): loaded, then the current animation is bound to it. custom: a user's
   * avatar (realisations are then retargeted onto it by the server; the caller realises again). */
  async setAvatar(url, { custom = true } = {}) {
    this.options.avatarUrl = url;
    this.options.customAvatar = custom;
    this.ready = this._loadAvatar();
    await this.ready;
    if (this.animation) this.setAnimation(this.animation, { keepTime: true });
    return this;
  }

  /** Realises an MMS on the server (POST /api/realize?format=glb; options.api) and loads it; on a
   * custom avatar the server retargets onto it. */
  async loadMms(mms, { params = {}, keepTime = false } = {}) {
    if (!this.options.api) throw new Error('MmsPlayer: loadMms needs options.api (an MmsApi)');
    await this.ready;
    const { glb, avatarWarnings } = await this.options.api.realizeGlb(mms, params, this.avatarRig);
    return this.loadGlb(glb, { keepTime, avatarWarnings });
  }

  /** Loads an animation GLB (ArrayBuffer). keepTime: keep the playhead (clamped) and play state.
   * avatarWarnings: what the server said the avatar cannot show (realizeGlb). */
  async loadGlb(arrayBuffer, { keepTime = false, avatarWarnings = [] } = {}) {
    const animation = readAnimationGlb(arrayBuffer);
    await this.ready;
    return this.setAnimation(animation, { keepTime, avatarWarnings });
  }

  /** Binds an animation to the avatar and draws it once, at `time` (clamped) if given, else at the
   * current time with keepTime (play state kept), else at 0 (paused). */
  setAnimation(animation, { keepTime = false, time = null, avatarWarnings = [] } = {}) {
    if (this._disposed) return { duration: 0, rows: [] };
    const { clip, missing, faceChannel, faceTargets } = bindAnimation(animation, this.avatar);
    const warnings = [...avatarWarnings];
    if (this.options.customAvatar && faceChannel && !faceTargets) {
      warnings.push('the avatar has no ARKit face blendshapes: facial expressions are not shown');
    }
    if (this.options.customAvatar && missing.length) {
      warnings.push(`the avatar lacks ${missing.length} animated joint(s): ${missing.slice(0, 5).join(', ')}`);
    }
    this.warnings = warnings;
    if (warnings.length) {
      for (const w of warnings) console.warn(`mms-player: ${w}`);
      this.dispatchEvent(new CustomEvent('warning', { detail: { warnings } }));
    }
    if (this.action) {
      this.action.stop();
      this.mixer.uncacheClip(this.action.getClip());
    }
    this.mixer.stopAllAction();
    this.action = this.mixer.clipAction(clip);
    this.action.setLoop(LoopOnce, 1);
    this.action.clampWhenFinished = true;
    this.action.play();
    this.animation = animation;
    this.missingNodes = missing;
    this.duration = animation.duration;
    this.rows = animation.rows;
    this.fps = animation.fps;
    if (!keepTime) this.pause();
    this.seek(time ?? (keepTime ? this._time : 0));
    const info = { duration: this.duration, rows: this.rows, nonmanuals: animation.nonmanuals || [] };
    this.dispatchEvent(new CustomEvent('load', { detail: info }));
    return info;
  }

  // ---- time ----

  get currentTime() { return this._time; }
  set currentTime(t) { this.seek(t); }
  get paused() { return !this._playing; }
  get playbackRate() { return this._rate; }
  /** Clamped to [MIN_RATE, MAX_RATE] (the widget rejects a rate outside instead); not a number: 1. */
  set playbackRate(r) {
    const v = Number(r);
    this._rate = Number.isFinite(v) ? Math.min(MAX_RATE, Math.max(MIN_RATE, v)) : 1;
  }

  /** Whether the caption (the current gloss over the view) is shown; options.caption must be on. */
  get captionVisible() { return Boolean(this.caption) && this.caption.el.style.display !== 'none'; }
  set captionVisible(on) { if (this.caption) this.caption.visible = !!on; }

  /** Renders exactly the pose at time t (clamped to [0, duration]); no state carried from earlier frames. */
  seek(t) {
    const time = Math.min(Math.max(Number(t) || 0, 0), this.duration || 0);
    this._time = time;
    this._seekedSinceTick = true;
    this._render();
    this.dispatchEvent(new CustomEvent('timeupdate', { detail: { time } }));
    return time;
  }

  play() {
    if (!this.action || this._playing) return;
    if (this.direction > 0 && this._time >= this.duration) this._time = 0;
    if (this.direction < 0 && this._time <= 0) this._time = this.duration;
    this._playing = true;
    this._lastTick = performance.now(); // the clock starts now, not at the next frame
    this._seekedSinceTick = true;
    this._schedule();
    this.dispatchEvent(new CustomEvent('play'));
  }

  pause() {
    if (!this._playing) return;
    this._playing = false;
    this.dispatchEvent(new CustomEvent('pause'));
  }

  toggle() { if (this._playing) this.pause(); else this.play(); }

  /** Steps by whole frames of the animation's frame rate (pauses first). */
  step(frames) {
    this.pause();
    const dt = 1 / (this.fps || 60);
    this.seek(Math.round(this._time / dt + frames) * dt);
  }

  activeRows(t = this._time) { return rowsAt(this.rows, t); }

  /** A frame at the next vsync, once. The loop runs only while playing or something waits to be drawn: a
   * paused player asks for no frames (an idle rAF loop cost ~13 % of a core in software WebGL). */
  _schedule() {
    if (!this._raf && !this._disposed) this._raf = requestAnimationFrame((n) => this._tick(n));
  }

  /** Something in view changed (camera, overlays, avatar): drawn at the next frame. */
  _invalidate() {
    this._dirty = true;
    this._schedule();
  }

  _tick(now) {
    this._raf = 0;
    if (this._disposed) return;
    if (this._playing) {
      this._schedule();
      // Real time, as video players keep it: the media time moves by the wall time since the last
      // frame, however long that frame took (slow frames are dropped, time is never stretched).
      const dt = Math.max(0, (now - this._lastTick) / 1000);
      this._lastTick = Math.max(now, this._lastTick);
      this._advance(dt * this._rate * this.direction);
    } else if (this._dirty && !this.suspended) {
      this._render();
    }
  }

  _advance(delta) {
    const from = this._time;
    let to = from + delta;
    let ended = false;
    if (to >= this.duration && delta > 0) {
      if (this.loop && this.duration > 0) to %= this.duration;
      else { to = this.duration; ended = true; }
    } else if (to <= 0 && delta < 0) {
      if (this.loop && this.duration > 0) to = this.duration + (to % this.duration);
      else { to = 0; ended = true; }
    }
    const inclusive = this._seekedSinceTick;
    if (delta > 0) {
      const wrapped = to < from;
      const spans = wrapped ? [[from, this.duration, inclusive], [0, to, true]] : [[from, to, inclusive]];
      for (const [a, b, inc] of spans) {
        for (const ev of crossings(this.rows, a, b, inc)) {
          this.dispatchEvent(new CustomEvent(ev.type, { detail: ev.detail }));
        }
      }
    }
    this.seek(to);
    this._seekedSinceTick = false;
    if (ended) {
      this._playing = false;
      this.dispatchEvent(new CustomEvent('pause'));
      this.dispatchEvent(new CustomEvent('ended'));
    }
  }

  // ---- rendering ----

  _render() {
    if (this._disposed) return;
    if (this.suspended || !this._drawable) { this._dirty = true; this._pose(); return; }
    const t0 = performance.now();
    this._pose();
    if (this.caption || this.handPaths.visible) { // the rows at t, found once per frame and only when shown
      const active = this.activeRows();
      this.caption?.show(active);
      this.handPaths.update(active);
    }
    const t1 = performance.now();
    this.renderer.render(this.scene, this.camera);
    const t2 = performance.now();
    this.lastFrame = { updateMs: t1 - t0, renderMs: t2 - t1, totalMs: t2 - t0 };
    this._dirty = false;
    this.dispatchEvent(new CustomEvent('frame', { detail: { time: this._time, ms: t2 - t0 } }));
  }

  /** The avatar posed at the current time (mixer from a clean state, world matrices). */
  _pose() {
    if (this.action) {
      // clampWhenFinished pauses the action at the end; a seek must start from a clean state.
      this.action.paused = false;
      this.action.enabled = true;
      this.mixer.setTime(this._time);
    }
    if (this.avatar) this.avatar.updateMatrixWorld(true);
  }

  /** Re-renders now (e.g. after a camera change) without touching the time. */
  render() { this._render(); }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.setSize(w, h);
  }

  setSize(w, h) {
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (this.nodes && this._autoFramed) this.setCamera(this.cameraName);
    this._render();
  }

  // ---- view ----

  get cameraPresets() { return CAMERA_PRESETS; }

  setCamera(name) {
    if (!CAMERA_PRESETS.includes(name)) name = 'front';
    this.cameraName = name;
    if (!this.nodes) return;
    const view = presetView(name, this.restJoints, this.avatarSize.height, this.camera.fov, this.camera.aspect);
    this.camera.position.copy(view.position);
    this.camera.lookAt(view.target);
    if (this.controls) { this.controls.target.copy(view.target); this.controls.update(); }
    this._autoFramed = true; // until the user orbits, a resize re-frames the preset
    this._invalidate();
  }

  set skeletonVisible(on) { if (this.skeletonHelper) this.skeletonHelper.visible = !!on; this._invalidate(); }
  get skeletonVisible() { return !!this.skeletonHelper?.visible; }

  /** Hand paths per row (POST /api/realize?format=paths); drawn for the current row while shown. */
  setHandPaths(data) { this.handPaths.setData(data); this._invalidate(); }
  set handPathsVisible(on) { this.handPaths.visible = !!on; this._invalidate(); }
  get handPathsVisible() { return this.handPaths.visible; }

  /** World position of a joint of the avatar as currently posed (for tests and overlays). */
  jointWorldPosition(name) {
    const o = this.nodes?.get(name);
    if (!o) return null;
    const p = o.getWorldPosition(new Vector3());
    return [p.x, p.y, p.z];
  }

  dispose() {
    if (this._disposed) return;
    this._disposed = true;
    cancelAnimationFrame(this._raf);
    this._resizeObserver.disconnect();
    this.controls?.dispose();
    this.mixer?.stopAllAction();
    this.handPaths.dispose();
    this.caption?.dispose();
    // Avatar geometry is shared with the other players of the page: only the context goes.
    this.renderer.dispose();
    this.renderer.forceContextLoss(); // frees the WebGL context at once (browsers cap live contexts)
    this.canvas.remove();
  }
}
