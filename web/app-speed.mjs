// The app itself at large N (issue "Speed to the limit", target 4): opens the page on a scenario at a speed
// (default: 1,000 AUVs at "max"), lets it warm up, then reads the app's status once a second and prints the
// real-time factor it reaches while drawing, its fps and its frame intervals. A measurement, no assertions
// beyond "the app runs and says no error".
//
//   node web/app-speed.mjs --url URL --mode webgl2|webgpu [--preset swarm:1000:auv] [--speed max]
//        [--warmup-secs 10] [--secs 20] [--out FILE.json]

import { writeFileSync } from 'node:fs';
import { MODE_FLAGS, check, fmt, launch, newRecordedPage, options, readStatus, sleep, waitForStatus } from './common.mjs';

function parseArgs(argv) {
    const args = options(argv, {
        url: {}, mode: { default: 'webgl2' }, preset: { default: 'swarm:1000:auv' }, speed: { default: 'max' },
        'warmup-secs': { default: 10, number: true }, secs: { default: 20, number: true }, out: {},
    }, usage);
    if (!args.url) usage('--url is required (e.g. http://127.0.0.1:8080/index.html)');
    if (!(args.mode in MODE_FLAGS)) usage(`--mode must be one of ${Object.keys(MODE_FLAGS).join(', ')}`);
    for (const [flag, v] of [['--warmup-secs', args.warmupSecs], ['--secs', args.secs]]) {
        if (!(Number.isFinite(v) && v >= 1)) usage(`${flag} must be a number >= 1`);
    }
    return args;
}

function usage(problem) {
    console.error(`app-speed: ${problem}`);
    console.error('usage: node web/app-speed.mjs --url URL --mode webgl2|webgpu [--preset NAME] [--speed max|FACTOR] ' +
        '[--warmup-secs S] [--secs S] [--out FILE]');
    process.exit(2);
}

const median = (xs) => {
    const s = [...xs].sort((a, b) => a - b);
    return s.length ? s[Math.floor(s.length / 2)] : NaN;
};

const args = parseArgs(process.argv.slice(2));
const url = new URL(args.url);
url.searchParams.set('preset', args.preset);
url.searchParams.set('speed', args.speed);
const browser = await launch(args.mode);
let result = null;
let failed = null;
try {
    const { page, errors } = await newRecordedPage(browser);
    await page.goto(url.href, { waitUntil: 'load', timeout: 180_000 });
    await waitForStatus(page, (s) => s.frames > 0 && s.sim_time_secs > 0, 'the app to run', 180_000, errors);
    await sleep(args.warmupSecs * 1000);
    const first = await readStatus(page);
    const samples = [];
    for (let k = 0; k < args.secs; k++) {
        await sleep(1000);
        samples.push(await readStatus(page));
    }
    const last = samples[samples.length - 1];
    check(!last.last_error, `the app reports an error: ${last.last_error}`);
    check(last.followers > 0 && last.speed === (args.speed === 'max' ? 'max' : `${Number(args.speed)}×`),
        `the page did not take preset/speed from the URL: ${JSON.stringify({ followers: last.followers, speed: last.speed })}`);
    const wallSecs = (last.frames - first.frames) > 0 ? args.secs : NaN;
    result = {
        mode: args.mode,
        backend: last.backend,
        adapter: last.adapter,
        preset: args.preset,
        speed: last.speed,
        followers: last.followers,
        // Simulated seconds over the measured wall seconds (the app's own meter is smoothed over ~1 s).
        real_time_factor: (last.sim_time_secs - first.sim_time_secs) / wallSecs,
        app_real_time_factor_median: median(samples.map((s) => s.real_time_factor)),
        fps_median: median(samples.map((s) => s.fps)),
        frame_ms_mean_median: median(samples.map((s) => s.frame_ms_mean)),
        frame_ms_worst_max: Math.max(...samples.map((s) => s.frame_ms_worst)),
        frame_ms_worst_median: median(samples.map((s) => s.frame_ms_worst)),
        max_speed_budget_ms_median: median(samples.map((s) => s.max_speed_budget_ms)),
        frames: last.frames - first.frames,
        measured_secs: args.secs,
    };
} catch (e) {
    failed = e.stack ?? String(e);
} finally {
    await browser.close();
}
if (failed) {
    console.error(`app-speed: FAIL: ${failed}`);
    process.exit(1);
}
console.log(`| mode | backend | followers | speed | real-time factor | fps | frame mean [ms] | frame worst [ms] (median / max of 1 s windows) | stepping budget [ms] |`);
console.log('|---|---|---|---|---|---|---|---|---|');
console.log(`| ${result.mode} | ${result.backend} | ${result.followers} | ${result.speed} | ${fmt(result.real_time_factor, 2)}× | ` +
    `${fmt(result.fps_median)} | ${fmt(result.frame_ms_mean_median)} | ${fmt(result.frame_ms_worst_median)} / ${fmt(result.frame_ms_worst_max)} | ` +
    `${fmt(result.max_speed_budget_ms_median)} |`);
if (args.out) writeFileSync(args.out, JSON.stringify(result, null, 2));
