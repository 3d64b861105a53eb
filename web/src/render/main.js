// The render page video export drives : window.mmsRender = {ready, load, seek, canvas}.
// It plays the animation GLB the server made for the job (load's `animation` URL): nothing is
// realised again here. Every frame is a pure function of t: the player seeks, then the page
// composes view and subtitles.
import { MmsApi, MmsPlayer } from '../player/index.js';
import { drawSubtitles } from './subtitles.js';

const api = new MmsApi('');
const stage = document.getElementById('stage');
const out = document.getElementById('out');
const ctx = out.getContext('2d');
// preserveDrawingBuffer: without subtitles the encoder takes the WebGL canvas itself (no copy into
// the 2D canvas), and its picture must still be there when the encoder reads it.
// antialias: a video is made once and watched many times; its frames are not on a clock.
const player = new MmsPlayer(stage, { api, avatarUrl: api.avatarUrl, orbit: false, caption: false, pixelRatio: 1,
  preserveDrawingBuffer: true, antialias: true });
let subtitles = null;

function setSize(width, height) {
  stage.style.width = `${width}px`;
  stage.style.height = `${height}px`;
  out.width = width;
  out.height = height;
  player.setSize(width, height);
}

// Milliseconds spent drawing the avatar (WebGL) and composing the output canvas (copying the WebGL
// picture out, subtitles): the driver reads them to tell rendering from readback. WebGL work runs
// when its pixels are needed, so with load({measure: true}) each step waits for its pixels (a
// 1-pixel read) and the figures are true; without it they are only the calls' own time.
const timings = { draw: 0, compose: 0 };
let measure = false;
const pixel = new Uint8Array(4);

function compose(t) {
  ctx.drawImage(player.canvas, 0, 0, out.width, out.height);
  if (subtitles) drawSubtitles(ctx, player.activeRows(t), out.width, out.height, subtitles);
}

window.mmsRender = {
  ready: player.ready.then(() => true),
  /** The canvas to encode: the 2D one when subtitles are drawn over the picture, else WebGL's own. */
  get canvas() { return subtitles ? out : player.canvas; },
  timings,
  async load({ animation, width = 1080, height = 1920, camera = 'front', subtitles: subs = false, options = {} } = {}) {
    measure = !!options.measure;
    timings.draw = 0;
    timings.compose = 0;
    await player.ready;
    setSize(Math.round(width), Math.round(height));
    const res = await fetch(animation);
    if (!res.ok) throw new Error(`the animation ${animation} could not be loaded (HTTP ${res.status})`);
    const info = await player.loadGlb(await res.arrayBuffer());
    player.setCamera(camera);
    subtitles = subs ? { ...(typeof subs === 'object' ? subs : {}) } : null;
    await this.seek(0);
    return { duration: info.duration, rows: info.rows };
  },
  async seek(t) {
    const t0 = performance.now();
    const time = player.seek(t);
    if (measure) {
      const gl = player.renderer.getContext();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
    }
    const t1 = performance.now();
    if (subtitles) compose(time);
    if (measure && subtitles) ctx.getImageData(0, 0, 1, 1);
    timings.draw += t1 - t0;
    timings.compose += performance.now() - t1;
    return time;
  },
};
