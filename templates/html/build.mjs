// Builds the viewer: the ES modules of templates/html/src bundled by esbuild into one classic script,
// templates/html/dist/viewer.js (three.js from npm included), with the WebAssembly text files the
// sources import (`import bytes from './x.wat'`) assembled by wabt and inlined as bytes; the page's
// boot script and style sheet minified beside it (dist/boot.js, dist/viewer.css: the page carries them
// uncompressed); three's Draco decoder copied beside it, for pages whose levels are Draco-compressed.
// Run from the repository root: `npm run build`.
import { copyFileSync, readFileSync, writeFileSync } from 'node:fs';
import * as esbuild from 'esbuild';
import initWabt from 'wabt';

const DIST = 'templates/html/dist';
const DRACO = 'node_modules/three/examples/jsm/libs/draco/gltf';

/** esbuild plugin: a .wat import is the assembled module's bytes (a Uint8Array). */
function webAssemblyText(wabt) {
  return {
    name: 'wat',
    setup(build) {
      build.onLoad({ filter: /\.wat$/ }, (args) => {
        const module = wabt.parseWat(args.path, readFileSync(args.path, 'utf8'));
        try {
          module.validate();
          return { contents: module.toBinary({}).buffer, loader: 'binary' };
        } finally {
          module.destroy();
        }
      });
    },
  };
}

await esbuild.build({
  entryPoints: ['templates/html/src/main.js'],
  bundle: true,
  format: 'iife',
  minify: true,
  target: 'es2020',
  legalComments: 'none',
  outfile: `${DIST}/viewer.js`,
  plugins: [webAssemblyText(await initWabt())],
  logLevel: 'warning',
});
for (const [name, loader] of [['boot.js', 'js'], ['viewer.css', 'css']]) {
  const source = readFileSync(`templates/html/${name}`, 'utf8');
  const { code } = await esbuild.transform(source, { loader, minify: true, legalComments: 'none', target: 'es2015' });
  writeFileSync(`${DIST}/${name}`, code);
}
for (const name of ['draco_wasm_wrapper.js', 'draco_decoder.wasm']) copyFileSync(`${DRACO}/${name}`, `${DIST}/${name}`);
