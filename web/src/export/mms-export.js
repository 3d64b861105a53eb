// In-page MP4 export (WebCodecs VideoEncoder + mediabunny's MP4 muxer), driving a render page that
// offers window.mmsRender: for frame k it awaits render.seek(k / fps), then encodes render.canvas. Any
// range of frames can be encoded alone (a chunk): its timestamps start at 0, its first frame is a key
// frame, so chunks join without re-encoding.
// Self-contained: the mediabunny namespace is passed in, so this module works bundled or served raw.

const PROGRESS_EVERY = 5; // frames between progress reports

/** H.264 codec strings to try, highest level first (level 5.2 covers 4K at 60 fps; Main as fallback). */
export const AVC_CODECS = ['avc1.640034', 'avc1.64002a', 'avc1.640028', 'avc1.4d0034', 'avc1.4d0028', 'avc1.42001f'];

export async function pickAvcCodec(width, height, fps, bitrate) {
  if (typeof VideoEncoder === 'undefined') throw new Error('WebCodecs VideoEncoder is not available (secure context?)');
  for (const codec of AVC_CODECS) {
    const cfg = { codec, width, height, bitrate, framerate: fps };
    try {
      const res = await VideoEncoder.isConfigSupported(cfg);
      if (res.supported) return codec;
    } catch {
      // try the next one
    }
  }
  throw new Error(`no H.264 encoder for ${width}x${height} at ${fps} fps in this browser`);
}

/** A bitrate for an avatar video: about 0.1 bits per pixel per frame, at least 1 Mbit/s. */
export const defaultBitrate = (width, height, fps) => Math.max(1e6, Math.round(width * height * fps * 0.1));

const WRITE_CHUNK = 4 * 1024 * 1024; // bytes per write handed to `onWrite`

/**
 * Encodes frames start..start+frames-1 of `render` at `fps` into an MP4. `onProgress(done, total)`
 * may return false to cancel (the export then throws 'cancelled'). With `onWrite(bytes, position)`
 * the file streams out while it is encoded (Fast Start by reserving the index: the frame count is
 * known), and the promise resolves to {size, ms}; without it, to {mp4: Uint8Array, ms}. `ms` says
 * where the time went: render (seek + draw), encode (handing frames to the encoder, waiting when it
 * is behind), mux (flushing the encoder and writing the index).
 */
export async function exportMp4(render, Mb, {
  fps, frames, start = 0, bitrate, keyFrameSeconds = 2, onProgress, onWrite,
} = {}) {
  const canvas = render.canvas;
  const { width, height } = canvas;
  const rate = bitrate || defaultBitrate(width, height, fps);
  const codec = await pickAvcCodec(width, height, fps, rate);
  let size = 0;
  const target = onWrite
    ? new Mb.StreamTarget(new WritableStream({
      async write(chunk) {
        size = Math.max(size, chunk.position + chunk.data.length);
        await onWrite(chunk.data, chunk.position);
      },
    }), { chunked: true, chunkSize: WRITE_CHUNK })
    : new Mb.BufferTarget();
  const format = new Mb.Mp4OutputFormat({ fastStart: onWrite ? 'reserve' : 'in-memory' });
  const output = new Mb.Output({ format, target });
  const source = new Mb.CanvasSource(canvas, {
    codec: 'avc', bitrate: rate, fullCodecString: codec, keyFrameInterval: keyFrameSeconds, latencyMode: 'quality',
  });
  output.addVideoTrack(source, { frameRate: fps, maximumPacketCount: frames });
  await output.start();
  const ms = { render: 0, encode: 0, mux: 0 };
  try {
    for (let k = 0; k < frames; k++) {
      const t0 = performance.now();
      await render.seek((start + k) / fps);
      const t1 = performance.now();
      await source.add(k / fps, 1 / fps);
      ms.render += t1 - t0;
      ms.encode += performance.now() - t1;
      if (onProgress && (k % PROGRESS_EVERY === PROGRESS_EVERY - 1 || k === frames - 1)) {
        if ((await onProgress(k + 1, frames)) === false) throw new Error('cancelled');
      }
    }
    const t2 = performance.now();
    await output.finalize();
    ms.mux = performance.now() - t2;
  } catch (err) {
    await output.cancel().catch(() => {});
    throw err;
  }
  return onWrite ? { size, ms } : { mp4: new Uint8Array(output.target.buffer), ms };
}

/** Base64 of bytes[start, start + length) (for handing the file to the driver in pieces). */
export function base64Slice(bytes, start, length) {
  const part = bytes.subarray(start, Math.min(bytes.length, start + length));
  let s = '';
  for (let i = 0; i < part.length; i += 0x8000) s += String.fromCharCode.apply(null, part.subarray(i, i + 0x8000));
  return btoa(s);
}

/** A PNG of the canvas as it is now: toBlob copies the pixels at once and encodes off the main thread. */
function snapshotPng(canvas) {
  return new Promise((resolve, reject) => canvas.toBlob(
    (b) => (b ? resolve(b) : reject(new Error('canvas.toBlob failed'))), 'image/png'));
}

/**
 * PNGs (base64) of frames start..start+count-1 (the ffmpeg route's frame grab). Encoding frame k
 * overlaps with drawing frame k+1.
 */
export async function pngFrames(render, start, count, fps) {
  const pending = [];
  for (let k = start; k < start + count; k++) {
    await render.seek(k / fps);
    pending.push(snapshotPng(render.canvas));
  }
  const out = [];
  for (const blob of await Promise.all(pending)) {
    const bytes = new Uint8Array(await blob.arrayBuffer());
    out.push(base64Slice(bytes, 0, bytes.length));
  }
  return out;
}
