// Sharing the user's own MMS: the text deflated (CompressionStream 'deflate-raw') and base64url-coded
// into the URL fragment (#mms=...), which never reaches a server; and the <mms-player> embed code.
import { el } from './dom.js';

const FORMAT = 'deflate-raw';

async function pipe(bytes, stream) {
  const out = new Blob([bytes]).stream().pipeThrough(stream);
  return new Uint8Array(await new Response(out).arrayBuffer());
}

function toBase64Url(bytes) {
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

function fromBase64Url(text) {
  const b64 = text.replace(/-/g, '+').replace(/_/g, '/');
  const bin = atob(b64 + '='.repeat((4 - (b64.length % 4)) % 4));
  return Uint8Array.from(bin, (c) => c.charCodeAt(0));
}

/** The MMS text as the fragment's value (deflated, base64url). */
export async function encodeMms(text) {
  return toBase64Url(await pipe(new TextEncoder().encode(text), new CompressionStream(FORMAT)));
}

/** The fragment's value back as MMS text; throws on anything that is not one. */
export async function decodeMms(value) {
  return new TextDecoder('utf-8', { fatal: true }).decode(await pipe(fromBase64Url(value), new DecompressionStream(FORMAT)));
}

/** The `mms` value of a #mms=... fragment, or null. */
export function fragmentMms(hash) {
  const params = new URLSearchParams(String(hash || '').replace(/^#/, ''));
  return params.get('mms');
}

/** A link to this page that opens `text`. */
export async function shareUrl(text, base = location.href) {
  const url = new URL(base);
  url.search = '';
  url.hash = `mms=${await encodeMms(text)}`;
  return url.toString();
}

const escapeAttr = (s) => s.replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;')
  .replace(/>/g, '&gt;').replace(/\r?\n/g, '&#10;');

/** The widget's embed code playing `text` from this server. */
export function embedCode(text, origin = location.origin) {
  return `<script type="module" src="${origin}/mms-player.js"></script>\n`
    + `<mms-player controls server="${origin}" mms="${escapeAttr(text.replace(/\s+$/, ''))}"></mms-player>`;
}

/** Opens the share dialog for `text`: the link (also put in the address bar) and the embed code. */
export async function openShareDialog(text, { onCopied = () => {} } = {}) {
  const link = await shareUrl(text);
  history.replaceState(null, '', link);
  const linkBox = el('textarea', { id: 'share-link', rows: 3, readonly: true, text: link });
  const embedBox = el('textarea', { id: 'share-embed', rows: 4, readonly: true, text: embedCode(text) });
  const copy = (box) => async () => {
    box.select();
    try { await navigator.clipboard.writeText(box.value); onCopied(); } catch { document.execCommand?.('copy'); }
  };
  const dialog = el('dialog', { class: 'share-dialog', 'aria-labelledby': 'share-title' },
    el('h2', { id: 'share-title', text: 'Share this MMS' }),
    el('label', { for: 'share-link', text: 'Link' }), linkBox,
    el('p', { class: 'note', text: `The MMS travels in the link itself (${link.length} characters); nothing is stored on the server.` }),
    el('label', { for: 'share-embed', text: 'Embed code' }), embedBox,
    el('div', { class: 'actions' },
      el('button', { class: 'btn', type: 'button', text: 'Copy link', onclick: copy(linkBox) }),
      el('button', { class: 'btn', type: 'button', text: 'Copy embed code', onclick: copy(embedBox) }),
      el('button', { class: 'btn primary', type: 'button', text: 'Close', onclick: () => dialog.close() })));
  dialog.addEventListener('close', () => dialog.remove());
  document.body.append(dialog);
  dialog.showModal();
  return { dialog, link };
}
