// The player's own CSS, installed once per document or shadow root the player lives in.

export const PLAYER_CSS = `
.mmsp-host { overflow: hidden; }
.mmsp-canvas { display: block; width: 100%; height: 100%; outline: none; touch-action: none; }
.mmsp-caption { position: absolute; left: 4%; right: 4%; bottom: 14px;
  display: flex; flex-direction: column; align-items: center; gap: 4px; pointer-events: none;
  font: 500 15px/1.3 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; }
.mmsp-caption[hidden] { display: none; }
.mmsp-caption-line { display: flex; flex-wrap: wrap; align-items: center; justify-content: center; gap: 6px;
  background: rgba(24, 30, 40, 0.78); color: #fff; padding: 5px 12px; border-radius: 15px;
  backdrop-filter: blur(4px); }
.mmsp-gloss { font-weight: 650; letter-spacing: 0.02em; }
.mmsp-chip { font-size: 11px; font-weight: 500; padding: 1px 7px; border-radius: 999px;
  background: rgba(255, 255, 255, 0.16); color: #e6ecf5; }
`;

export function installStyles(element) {
  const root = element.getRootNode();
  const target = root instanceof ShadowRoot ? root : document.head;
  if (target.querySelector?.('style[data-mmsp]')) return;
  const style = document.createElement('style');
  style.dataset.mmsp = '';
  style.textContent = PLAYER_CSS;
  target.appendChild(style);
}
