// Lights, background and floor: a soft, neutral studio look that keeps the hands readable.
import {
  BufferAttribute, BufferGeometry, CanvasTexture, CircleGeometry, Color, DirectionalLight, HemisphereLight, Mesh,
  GLSL3, MeshBasicMaterial, NeutralToneMapping, RawShaderMaterial, SRGBColorSpace,
} from 'three';

/**
 * The backdrop: a vertical gradient between two sRGB colours, blended in sRGB as a 2D canvas gradient
 * is, on one triangle that covers the view. Not `scene.background` with a gradient texture: in software
 * WebGL its per-pixel sRGB decode and encode cost ~18 ms of every frame (the editor's view), this ~1 ms.
 */
function backdrop(top, bottom) {
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(new Float32Array([-1, -1, 0, 3, -1, 0, -1, 3, 0]), 3));
  const [t, b] = [new Color(top), new Color(bottom)].map((c) => c.getRGB(new Color(), SRGBColorSpace).toArray());
  const material = new RawShaderMaterial({
    uniforms: { top: { value: t }, bottom: { value: b } },
    vertexShader: `precision highp float;
in vec3 position;
out float vY;
void main() { vY = position.y * 0.5 + 0.5; gl_Position = vec4(position.xy, 1.0, 1.0); }`,
    fragmentShader: `precision mediump float;
uniform vec3 top;
uniform vec3 bottom;
in float vY;
out vec4 colour;
void main() { colour = vec4(mix(bottom, top, clamp(vY, 0.0, 1.0)), 1.0); }`,
    glslVersion: GLSL3, depthTest: false, depthWrite: false, toneMapped: false,
  });
  const mesh = new Mesh(geometry, material);
  mesh.name = 'backdrop';
  mesh.frustumCulled = false; // it ignores the camera: its corners are the view's
  mesh.renderOrder = -1; // drawn first; everything else draws over it
  return mesh;
}

function contactShadow() {
  const c = document.createElement('canvas');
  c.width = c.height = 128;
  const g = c.getContext('2d');
  const grad = g.createRadialGradient(64, 64, 0, 64, 64, 64);
  grad.addColorStop(0, 'rgba(20,30,45,0.35)');
  grad.addColorStop(1, 'rgba(20,30,45,0)');
  g.fillStyle = grad;
  g.fillRect(0, 0, 128, 128);
  const tex = new CanvasTexture(c);
  const disc = new Mesh(new CircleGeometry(0.45, 48),
    new MeshBasicMaterial({ map: tex, transparent: true, depthWrite: false }));
  disc.rotation.x = -Math.PI / 2;
  disc.position.y = 0.001;
  return disc;
}

/** The backdrop's colours (sRGB), top and bottom of the view. */
export const BACKDROP = { top: '#f4f6f9', bottom: '#d9dee6' };

/** The backdrop as CSS (the same sRGB blend): what the canvas shows through before its first frame. */
export const BACKDROP_CSS = `linear-gradient(${BACKDROP.top}, ${BACKDROP.bottom})`;

export function buildStage(scene, renderer) {
  renderer.toneMapping = NeutralToneMapping;
  renderer.toneMappingExposure = 1.0;
  scene.add(backdrop(BACKDROP.top, BACKDROP.bottom));
  const hemi = new HemisphereLight(new Color('#ffffff'), new Color('#9aa3ad'), 1.6);
  scene.add(hemi);
  const key = new DirectionalLight('#fff5ea', 2.2);
  key.position.set(-1.5, 2.6, 2.4);
  scene.add(key);
  const fill = new DirectionalLight('#e8f0ff', 0.8);
  fill.position.set(2.0, 1.6, 1.8);
  scene.add(fill);
  const rim = new DirectionalLight('#ffffff', 1.0);
  rim.position.set(0.5, 2.2, -2.5);
  scene.add(rim);
  scene.add(contactShadow());
}
