// Compare the browser speed of two web builds (e.g. with and without wasm SIMD) in one Chromium session:
// both pages are loaded, both apps paused (Space), then window.__containment_api.bench runs alternately
// (A B A B ...) so that machine load hits both alike. Prints a Markdown table; measurements, no assertions.
//
//   node web/bench-compare.mjs --mode webgl2|webgpu --a NAME=URL --b NAME=URL [--model auv] [--followers 1000]
//        [--steps 300] [--rounds 3] [--out FILE.json]

import { writeFileSync } from 'node:fs';
import { MODE_FLAGS, launch, newRecordedPage, options, waitForStatus, fmt } from './common.mjs';

function parseArgs(argv) {
    const args = options(argv, {
        mode: { default: 'webgl2' }, a: {}, b: {}, model: { default: 'auv' },
        followers: { default: 1000, number: true }, steps: { default: 300, number: true },
        rounds: { default: 3, number: true }, out: {},
    }, usage);
    const named = (text) => {
        const k = text.indexOf('=');
        if (k < 1) usage(`expected NAME=URL, got ${text}`);
        return { name: text.slice(0, k), url: text.slice(k + 1) };
    };
    if (!(args.mode in MODE_FLAGS)) usage(`--mode must be one of ${Object.keys(MODE_FLAGS).join(', ')}`);
    if (!args.a || !args.b) usage('--a and --b are required');
    args.a = named(args.a);
    args.b = named(args.b);
    for (const k of ['followers', 'steps', 'rounds']) {
        if (!(Number.isInteger(args[k]) && args[k] >= 1)) usage(`--${k} must be a positive integer`);
    }
    return args;
}

function usage(problem) {
    console.error(`bench-compare: ${problem}`);
    console.error('usage: node web/bench-compare.mjs --mode webgl2|webgpu --a NAME=URL --b NAME=URL ' +
        '[--model auv] [--followers N] [--steps N] [--rounds N] [--out FILE]');
    process.exit(2);
}

const args = parseArgs(process.argv.slice(2));
const browser = await launch(args.mode);
const rows = [];
let failed = null;
try {
    const pages = [];
    for (const build of [args.a, args.b]) {
        const { page, errors } = await newRecordedPage(browser);
        await page.goto(build.url, { waitUntil: 'load', timeout: 180_000 });
        await waitForStatus(page, (s) => s.frames > 0 && s.sim_time_secs > 0, `${build.name} to run`, 120_000, errors);
        // Pause the app so that its own stepping does not compete with the benchmark.
        await page.focus('#the_canvas_id');
        await page.keyboard.press('Space');
        await waitForStatus(page, (s) => s.playing === false, `${build.name} to pause`, 10_000, errors);
        pages.push({ build, page });
    }
    for (let round = 0; round < args.rounds; round++) {
        for (const { build, page } of pages) {
            const r = await page.evaluate(([m, n, s]) => window.__containment_api.bench(m, n, s),
                [args.model, args.followers, args.steps]);
            rows.push({ build: build.name, round, ...r });
        }
    }
} catch (e) {
    failed = e.stack ?? String(e);
} finally {
    await browser.close();
}
if (failed) {
    console.error(`bench-compare: FAIL: ${failed}`);
    process.exit(1);
}
console.log(`| build | round | followers | steps | wall [s] | ns per follower-step | follower-steps/s | real-time factor |`);
console.log('|---|---|---|---|---|---|---|---|');
for (const r of rows) {
    console.log(`| ${r.build} | ${r.round} | ${r.followers} | ${r.steps} | ${fmt(r.wall_secs, 3)} | ${fmt(r.ns_per_follower_step, 0)} | ` +
        `${r.follower_steps_per_sec.toExponential(2)} | ${fmt(r.real_time_factor, 3)}× |`);
}
for (const b of [args.a.name, args.b.name]) {
    const best = Math.min(...rows.filter((r) => r.build === b).map((r) => r.ns_per_follower_step));
    console.log(`best ${b}: ${fmt(best, 0)} ns per follower-step, real-time factor ${fmt(1e6 / (best * args.followers), 3)}× ` +
        `at ${args.followers} ${args.model} followers, dt = 1 ms (${args.mode})`);
}
if (args.out) writeFileSync(args.out, JSON.stringify({ mode: args.mode, rows }, null, 2) + '\n');
