// Styles of <mms-player>, inside its shadow root. The spinner steps every 0.3 s: where software draws
// the page, each step is a compositor frame that holds the GPU process ~70-95 ms (docs/web.md).
export const WIDGET_CSS = `
:host { display: inline-block; position: relative; width: 360px; height: 480px; border-radius: 10px; overflow: hidden;
  background: #e9edf2; font: 13px/1.3 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; contain: content; }
:host(:focus-visible) { outline: 3px solid #4c6ef5; outline-offset: 2px; }
.view { position: absolute; inset: 0; }
.controls { position: absolute; left: 8px; right: 8px; bottom: 8px; display: flex; align-items: center; gap: 8px;
  padding: 5px 10px 5px 5px; border-radius: 999px; background: rgba(24, 30, 40, 0.72); color: #fff;
  backdrop-filter: blur(4px); }
.controls[hidden] { display: none; }
:host([controls]) .view .mmsp-caption { bottom: 56px; }
.play { flex: none; width: 28px; height: 28px; border-radius: 50%; border: 0; background: #fff; cursor: pointer; position: relative; }
.play::before { content: ""; position: absolute; left: 10px; top: 8px; border-style: solid; border-width: 6px 0 6px 10px;
  border-color: transparent transparent transparent #1d2430; }
.play.playing::before { left: 9px; top: 8px; width: 3px; height: 12px; border: 0; background: #1d2430; box-shadow: 6px 0 0 #1d2430; }
input[type="range"] { flex: 1; min-width: 40px; accent-color: #91a7ff; }
.clock { font: 12px ui-monospace, Menlo, Consolas, monospace; white-space: nowrap; opacity: 0.9; }
.error { position: absolute; left: 10px; right: 10px; top: 10px; padding: 8px 10px; border-radius: 8px; background: #fde8ef;
  color: #a61e4d; white-space: pre-wrap; font-size: 12px; }
.error[hidden] { display: none; }
.error .hint { margin-top: 3px; color: #5c1130; font-style: italic; }
.loading { position: absolute; inset: 0; display: flex; flex-direction: column; align-items: center;
  justify-content: center; gap: 10px; color: #3b4656; background: rgba(233, 237, 242, 0.85); pointer-events: none; }
.loading[hidden] { display: none; }
.spinner { width: 34px; height: 34px; border-radius: 50%; border: 4px solid rgba(59, 70, 86, 0.2);
  border-top-color: #3b5bdb; animation: mmsp-spin 2.4s steps(8) infinite; }
@keyframes mmsp-spin { to { transform: rotate(360deg); } }
@media (prefers-reduced-motion: reduce) { .spinner { animation-duration: 6s; } }
`;
