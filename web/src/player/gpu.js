// What draws WebGL on this page: a GPU, or the CPU (SwiftShader, llvmpipe: a machine without a usable
// GPU, a VM, a remote desktop). There, multisampling costs about a quarter of every frame.

const SOFTWARE = /swiftshader|llvmpipe|softpipe|software|basic render driver/i;
let software; // per page, once the first player's context has told

/** The renderer's name as a WebGL context reports it. */
function rendererName(gl) {
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  return String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER) || '');
}

/**
 * A canvas for a WebGLRenderer and whether it multisamples. `attributes`: the context attributes the
 * renderer asks for (without antialias); `antialias`: true, false, or 'auto' (multisampled unless the
 * CPU draws WebGL here). The page's first 'auto' finds out on the context it makes on the canvas without
 * multisampling: where the CPU draws, the renderer takes that very context (a canvas answers its existing
 * context to every getContext), so no context is made twice there (each costs ~130 ms in SwiftShader);
 * a GPU's is released and the renderer makes a multisampled one on a fresh canvas.
 */
export function rendererCanvas(attributes, antialias = 'auto') {
  if (antialias !== 'auto') return { canvas: document.createElement('canvas'), antialias: Boolean(antialias) };
  if (software === undefined) {
    const canvas = document.createElement('canvas');
    const gl = canvas.getContext('webgl2', { ...attributes, antialias: false });
    if (!gl) return { canvas, antialias: false }; // the renderer fails on it and says why
    software = SOFTWARE.test(rendererName(gl));
    if (software) return { canvas, antialias: false };
    gl.getExtension('WEBGL_lose_context')?.loseContext();
  }
  return { canvas: document.createElement('canvas'), antialias: !software };
}
