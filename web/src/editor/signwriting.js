// SignWriting (FSW) as SVG: @sutton-signwriting/font-ttf lays the symbols out; its TrueType fonts are
// served with the page (vite copies them into web/dist), so nothing is fetched from elsewhere. The
// fonts (about 10 MB) load only when the first SignWriting is shown.
import { signSvg } from '@sutton-signwriting/font-ttf/fsw/fsw.mjs';
import lineUrl from '@sutton-signwriting/font-ttf/font/SuttonSignWritingLine.ttf?url';
import fillUrl from '@sutton-signwriting/font-ttf/font/SuttonSignWritingFill.ttf?url';

let fontsAdded = false;
// An FSW sign (optional sequence prefix, box, symbols with coordinates): nothing else reaches innerHTML.
const FSW_SIGN = /^(A(S[123][0-9a-f]{2}[0-5][0-9a-f])+)?[BLMR]\d{3}x\d{3}(S[123][0-9a-f]{2}[0-5][0-9a-f]\d{3}x\d{3})*$/;

function addFonts() {
  if (fontsAdded) return;
  fontsAdded = true;
  const style = document.createElement('style');
  style.textContent = `@font-face { font-family: "SuttonSignWritingLine"; src: url("${lineUrl}") format("truetype"); }
@font-face { font-family: "SuttonSignWritingFill"; src: url("${fillUrl}") format("truetype"); }`;
  document.head.append(style);
}

/** An SVG element drawing the FSW sign, or null when the text is not an FSW sign. */
export function signWritingSvg(fsw) {
  if (!FSW_SIGN.test(fsw || '')) return null;
  addFonts();
  const holder = document.createElement('span');
  holder.className = 'sw-sign';
  holder.innerHTML = signSvg(fsw);
  const svg = holder.querySelector('svg');
  if (!svg || svg.getAttribute('width') === '1') return null;
  svg.setAttribute('role', 'img');
  svg.setAttribute('aria-label', `SignWriting ${fsw}`);
  return holder;
}
