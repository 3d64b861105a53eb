// Two builds into web/dist/: the pages (editor, render page; `vite build`) and the widget library
// (`vite build --mode widget`: one self-contained ES module, three bundled, at web/dist/mms-player.js).
import { resolve } from 'node:path';
import { defineConfig } from 'vite';

const web = resolve(import.meta.dirname, 'web');

export default defineConfig(({ mode }) => {
  if (mode === 'widget') {
    return {
      root: web,
      publicDir: false,
      build: {
        outDir: resolve(web, 'dist'),
        emptyOutDir: false,
        target: 'es2022',
        minify: 'esbuild',
        lib: { entry: resolve(web, 'src/widget/mms-player.js'), formats: ['es'], fileName: () => 'mms-player.js' },
        rollupOptions: { output: { inlineDynamicImports: true } },
      },
    };
  }
  return {
    root: web,
    base: './',
    publicDir: resolve(web, 'public'),
    build: {
      outDir: resolve(web, 'dist'),
      emptyOutDir: true,
      target: 'es2022',
      chunkSizeWarningLimit: 1000,
      rollupOptions: {
        input: { index: resolve(web, 'index.html'), render: resolve(web, 'render.html') },
      },
    },
  };
});
