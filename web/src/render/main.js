// The render page video export drives (contract 8): window.mmsRender = {ready, load, seek, canvas}.
// It plays the animation GLB the server made for the job (load's `animation` URL): nothing is
// realised again here. Every frame is a pure function of t: the player seeks, then the page
// composes view and subtitles.
import { MmsApi, MmsPlayer } from '../player/index.js';
import { drawSubtitles } from './subtitles.js';

const api = new MmsApi('');
const stage = document.getElementById('stage');
const out = document.getElementById('out');
const ctx = out.getContext('2d');
const player = new MmsPlayer(stage, { api, avatarUrl: api.avatarUrl, orbit: false, caption: false, pixelRatio: 1 });
let subtitles = null;

function setSize(width, height) {
  stage.style.width = `${width}px`;
  stage.style.height = `${height}px`;
  out.width = width;
  out.height = height;
  player.setSize(width, height);
}

function compose(t) {
  ctx.drawImage(player.canvas, 0, 0, out.width, out.height);
  if (subtitles) drawSubtitles(ctx, player.activeRows(t), out.width, out.height, subtitles);
}

window.mmsRender = {
  ready: player.ready.then(() => true),
  canvas: out,
  async load({ animation, width = 1080, height = 1920, camera = 'front', subtitles: subs = false } = {}) {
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
    const time = player.seek(t);
    compose(time);
    return time;
  },
};
