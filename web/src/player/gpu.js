// What draws WebGL on this page: a GPU, or the CPU (SwiftShader, llvmpipe: a machine without a usable
// GPU, a VM, a remote desktop). Asked once per page, on a throwaway context that is released at once.

const SOFTWARE = /swiftshader|llvmpipe|softpipe|software|basic render driver/i;
let cached;

/** The WebGL renderer's name as the browser reports it ('' when WebGL2 is not available). */
export function rendererName() {
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    if (!gl) return '';
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER) || '');
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return name;
  } catch {
    return '';
  }
}

/** Whether the CPU draws WebGL here (then multisampling costs about a quarter of every frame). */
export function softwareRendered() {
  if (cached === undefined) cached = SOFTWARE.test(rendererName());
  return cached;
}
