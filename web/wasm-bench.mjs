// Times builds of web/wasm-bench (the core in wasm, no app) in node, alternating them
// (A B A B ...) in one process so that machine load hits all alike. Prints a Markdown table of ns
// per follower-step (or per plant evaluation with --plant); measurements, no assertions.
//
//   cargo build --release --manifest-path web/wasm-bench/Cargo.toml --target wasm32-unknown-unknown
//   node --no-liftoff web/wasm-bench.mjs [--model auv|di] [--followers 1000] [--steps 200] [--rounds 6] [--plant]
//        NAME=FILE.wasm [NAME=FILE.wasm ...]
//
// Run node with --no-liftoff so that every round times V8's optimising tier (as a long run in Chromium does).

import { readFileSync } from 'node:fs';
import { parseArgs } from 'node:util';

function usage(problem) {
    console.error(`wasm-bench: ${problem}`);
    console.error('usage: node web/wasm-bench.mjs [--model auv|di] [--followers N] [--steps N] [--rounds N] ' +
        '[--plant] NAME=FILE.wasm ...');
    process.exit(2);
}

let parsed;
try {
    parsed = parseArgs({
        args: process.argv.slice(2),
        allowPositionals: true,
        options: {
            model: { type: 'string', default: 'auv' }, followers: { type: 'string', default: '1000' },
            steps: { type: 'string', default: '200' }, rounds: { type: 'string', default: '6' },
            plant: { type: 'boolean', default: false },
        },
    });
} catch (e) {
    usage(e.message);
}
const { values: o, positionals } = parsed;
const MODELS = ['auv', 'di'];
if (!MODELS.includes(o.model)) usage(`--model must be one of ${MODELS.join(', ')}, got ${o.model}`);
const count = (name) => {
    const n = Number(o[name]);
    if (!Number.isInteger(n) || n < 1) usage(`--${name} must be a positive integer, got ${o[name]}`);
    return n;
};
const [followers, steps, rounds] = ['followers', 'steps', 'rounds'].map(count);
if (positionals.length === 0) usage('give at least one NAME=FILE.wasm');
const builds = positionals.map((p) => {
    const k = p.indexOf('=');
    if (k < 1) usage(`expected NAME=FILE.wasm, got ${p}`);
    return { name: p.slice(0, k), file: p.slice(k + 1) };
});

// The example imports nothing it calls; any import that is called is a bug worth seeing.
const noImports = new Proxy({}, {
    get: (_, module) => new Proxy({}, {
        get: (__, field) => () => { throw new Error(`wasm-bench: the module called its import ${String(module)}.${String(field)}`); },
    }),
});
const PLANT_EVALUATIONS = 1_000_000;
for (const b of builds) {
    let bytes;
    try {
        bytes = readFileSync(b.file);
    } catch (e) {
        usage(`${b.name}: cannot read ${b.file} (${e.code ?? e.message}); build it with cargo build --release ` +
            '--manifest-path web/wasm-bench/Cargo.toml --target wasm32-unknown-unknown');
    }
    let instance;
    try {
        ({ instance } = await WebAssembly.instantiate(bytes, noImports));
    } catch (e) {
        usage(`${b.name}: ${b.file} is not a WebAssembly module this node can run (${e.message})`);
    }
    b.api = instance.exports;
    for (const f of ['setup', 'run', 'plant']) {
        if (typeof b.api[f] !== 'function') usage(`${b.name}: ${b.file} has no export ${f} (not a wasm_bench build?)`);
    }
    if (o.plant) {
        b.api.plant(PLANT_EVALUATIONS);
    } else {
        const code = b.api.setup(followers, MODELS.indexOf(o.model));
        if (code !== 0) usage(`${b.name}: setup failed with code ${code}`);
        b.api.run(steps); // warm-up
    }
    b.ns = [];
}
for (let r = 0; r < rounds; r++) {
    for (const b of builds) {
        const t0 = performance.now();
        if (o.plant) {
            b.api.plant(PLANT_EVALUATIONS);
        } else if (b.api.run(steps) !== 0) {
            throw new Error(`wasm-bench: ${b.name}: a step failed`);
        }
        const ms = performance.now() - t0;
        b.ns.push((ms * 1e6) / (o.plant ? PLANT_EVALUATIONS : followers * steps));
    }
}
const what = o.plant ? 'ns per plant evaluation' : `ns per follower-step (${followers} ${o.model}, ${steps} steps)`;
console.log(`| build | ${what}, each round | min | median |`);
console.log('|---|---|---|---|');
for (const b of builds) {
    const sorted = [...b.ns].sort((x, y) => x - y);
    const fmt = (v) => v.toFixed(o.plant ? 1 : 0);
    console.log(`| ${b.name} | ${b.ns.map(fmt).join(' ')} | ${fmt(sorted[0])} | ${fmt(sorted[Math.floor(sorted.length / 2)])} |`);
}
