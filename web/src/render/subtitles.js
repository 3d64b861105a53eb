// Burned-in subtitles for video: the current gloss, drawn by the page onto the output canvas.
import { captionRows, captionText } from '../player/rows.js';

export function drawSubtitles(ctx, rows, width, height, opts = {}) {
  const text = captionRows(rows).map(captionText).join('  ·  ');
  if (!text) return;
  const size = Math.round((opts.fontSize || 0.042) * Math.min(width, height * 0.75) * (width < height ? 1.4 : 1));
  ctx.save();
  ctx.font = `600 ${size}px system-ui, "DejaVu Sans", sans-serif`;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  const w = Math.min(ctx.measureText(text).width + size * 1.4, width * 0.94);
  const h = size * 1.7;
  const x = width / 2;
  const y = height * (opts.position || 0.9);
  ctx.fillStyle = 'rgba(20, 26, 36, 0.78)';
  ctx.beginPath();
  ctx.roundRect(x - w / 2, y - h / 2, w, h, h / 2);
  ctx.fill();
  ctx.fillStyle = '#ffffff';
  ctx.fillText(text, x, y, width * 0.9);
  ctx.restore();
}
