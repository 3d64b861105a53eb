// Installs window.mmsExport on a render page: `import { install } from '/export/install.js'`
// after the page has set window.mmsRender. The driver (server/video/) calls these functions.
import { base64Slice, defaultBitrate, exportMp4, pickAvcCodec, pngFrames } from './mms-export.js';

export function install(Mb, render = window.mmsRender) {
  window.mmsExport = {
    /** Encodes opts.frames frames from opts.start; the file streams to the driver through
     *  window.mmsExportWrite(base64, position); -> {size, ms}. */
    async encode(opts) {
      if (!Mb) throw new Error('the MP4 muxer (npm mediabunny) is not installed: run npm ci, or use route=ffmpeg');
      const progress = window.mmsExportProgress; // exposed by the driver, may return false = cancel
      const write = window.mmsExportWrite;
      if (!write) throw new Error('window.mmsExportWrite is missing: the driver must expose it before encode()');
      return exportMp4(render, Mb, {
        ...opts,
        onProgress: progress ? (d, n) => progress(d, n) : undefined,
        onWrite: (bytes, position) => write(base64Slice(bytes, 0, bytes.length), position),
      });
    },
    async canEncode(width, height, fps) {
      if (!Mb) return false;
      try {
        return !!(await pickAvcCodec(width, height, fps, defaultBitrate(width, height, fps)));
      } catch {
        return false;
      }
    },
    pngFrames(start, count, fps) { return pngFrames(render, start, count, fps); },
  };
  return window.mmsExport;
}
