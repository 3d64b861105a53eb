// Three builds into web/dist/: the pages (editor, render page; `vite build`), the widget library
// (`vite build --mode widget`: one self-contained ES module, three bundled, at web/dist/mms-player.js)
// and the in-page video export modules (`vite build --mode export`: web/dist/export/install.js,
// mms-export.js and mediabunny.mjs, the MP4 muxer). The server serves only web/dist at run time.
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
  if (mode === 'export') {
    return {
      root: web,
      publicDir: false,
      build: {
        outDir: resolve(web, 'dist', 'export'),
        emptyOutDir: false,
        target: 'es2022',
        minify: 'esbuild',
        lib: {
          entry: {
            install: resolve(web, 'src/export/install.js'),
            'mms-export': resolve(web, 'src/export/mms-export.js'),
            // the muxer's own minified bundle (node_modules only at build time)
            mediabunny: resolve(import.meta.dirname, 'node_modules/mediabunny/dist/bundles/mediabunny.min.mjs'),
          },
          formats: ['es'],
          fileName: (_format, name) => (name === 'mediabunny' ? 'mediabunny.mjs' : `${name}.js`),
        },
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
