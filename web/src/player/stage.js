// Lights, background and floor: a soft, neutral studio look that keeps the hands readable.
import {
  CanvasTexture, CircleGeometry, Color, DirectionalLight, HemisphereLight, Mesh, MeshBasicMaterial,
  NeutralToneMapping, SRGBColorSpace,
} from 'three';

function gradientTexture(top, bottom) {
  const c = document.createElement('canvas');
  c.width = 2;
  c.height = 256;
  const g = c.getContext('2d');
  const grad = g.createLinearGradient(0, 0, 0, 256);
  grad.addColorStop(0, top);
  grad.addColorStop(1, bottom);
  g.fillStyle = grad;
  g.fillRect(0, 0, 2, 256);
  const tex = new CanvasTexture(c);
  tex.colorSpace = SRGBColorSpace;
  return tex;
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

export function buildStage(scene, renderer) {
  renderer.toneMapping = NeutralToneMapping;
  renderer.toneMappingExposure = 1.0;
  scene.background = gradientTexture('#f4f6f9', '#d9dee6');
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
