// Editor keys (ignored while typing in a field): space play/pause, ←/→ one frame (Shift: one second),
// Home/End, J/K/L shuttle (J backwards, K stop, L forwards; pressing J or L again speeds up to 2×).
const RATES = [1, 1.5, 2];

function typing(target) {
  const tag = target?.tagName;
  if (target?.isContentEditable) return true;
  if (tag === 'TEXTAREA' || tag === 'SELECT') return true;
  return tag === 'INPUT' && !['checkbox', 'radio', 'button', 'range'].includes(target.type);
}

/** beforePlay(): true when it already took over the key (e.g. leaving a preview, then playing). */
export function installKeyboard(player, onRateChange = () => {}, { beforePlay = () => false } = {}) {
  const shuttle = (dir) => {
    if (!player.paused && player.direction === dir) {
      const i = RATES.indexOf(player.playbackRate);
      player.playbackRate = RATES[Math.min(i + 1, RATES.length - 1)] ?? 1;
    } else {
      player.direction = dir;
      player.playbackRate = 1;
      player.play();
    }
    onRateChange();
  };
  document.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey || typing(e.target)) return;
    const key = e.key;
    let handled = true;
    if (key === ' ' || key === 'Spacebar') {
      player.direction = 1;
      if (beforePlay()) player.play(); else player.toggle();
    }
    else if (key === 'ArrowRight') { if (e.shiftKey) { player.pause(); player.seek(player.currentTime + 1); } else player.step(1); }
    else if (key === 'ArrowLeft') { if (e.shiftKey) { player.pause(); player.seek(player.currentTime - 1); } else player.step(-1); }
    else if (key === 'Home') { player.pause(); player.seek(0); }
    else if (key === 'End') { player.pause(); player.seek(player.duration); }
    else if (key === 'k' || key === 'K') { player.pause(); player.direction = 1; }
    else if (key === 'l' || key === 'L') shuttle(1);
    else if (key === 'j' || key === 'J') shuttle(-1);
    else handled = false;
    if (handled) e.preventDefault();
  });
}
