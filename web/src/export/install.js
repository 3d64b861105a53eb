// Installs window.mmsExport on a render page: `import { install } from '/export/install.js'`
// after the page has set window.mmsRender. The driver (server/video/) calls these functions.
import { base64Slice, defaultBitrate, exportMp4, pickAvcCodec, pngFrames } from './mms-export.js';

export function install(Mb, render = window.mmsRender) {
  let last = null;
  window.mmsExport = {
    /** Encodes; the file streams to the driver through window.mmsExportWrite(base64, position). */
    async encode(opts) {
      last = null;
      if (!Mb) throw new Error('the MP4 muxer (npm mediabunny) is not installed: run npm ci, or use route=ffmpeg');
      const progress = window.mmsExportProgress; // exposed by the driver, may return false = cancel
      const write = window.mmsExportWrite;
      const result = await exportMp4(render, Mb, {
        ...opts,
        onProgress: progress ? (d, n) => progress(d, n) : undefined,
        onWrite: write ? (bytes, position) => write(base64Slice(bytes, 0, bytes.length), position) : undefined,
      });
      if (typeof result === 'number') return result;
      last = result;
      return last.length;
    },
    async canEncode(width, height, fps) {
      if (!Mb) return false;
      try {
        return !!(await pickAvcCodec(width, height, fps, defaultBitrate(width, height, fps)));
      } catch {
        return false;
      }
    },
    chunk(start, length) { return base64Slice(last, start, length); },
    release() { last = null; },
    pngFrames(start, count, fps) { return pngFrames(render, start, count, fps); },
  };
  return window.mmsExport;
}
