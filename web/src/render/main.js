// The render page video export drives (contract 8): window.mmsRender = {ready, load, seek, canvas}.
// Every frame is a pure function of t: the player seeks, then the page composes view and subtitles.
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

/** REALIZE_PARAMS: render options that are realisation options, passed on to /api/realize. */
const REALIZE_PARAMS = ['mode', 'without_inflection', 'ignore_gloss_duration', 'mirror', 'fps'];

window.mmsRender = {
  ready: player.ready.then(() => true),
  canvas: out,
  async load({ mms, options = {}, width = 1080, height = 1920, camera = 'front', subtitles: subs = false } = {}) {
    await player.ready;
    setSize(Math.round(width), Math.round(height));
    const params = Object.fromEntries(REALIZE_PARAMS.filter((k) => k in options).map((k) => [k, options[k]]));
    const info = await player.loadMms(mms, { params });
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
