// Browser end-to-end test of the containment web app, driving Debian's Chromium through playwright-core.
//
//   node web/e2e.mjs --url http://127.0.0.1:PORT/ --mode webgl2|webgpu [--out DIR] [--timeout-secs N]
//
// It checks, in this order: the page loads and the app publishes its status (window.__containment, written by
// src/app/web.rs after every frame) without a crash message; the rendering backend is the one the flag set asks
// for; simulation time advances; a scripted interaction (Space on the canvas = play/pause) flips `playing` and
// flipping it back resumes the clock; the screenshot of the page is not blank; no console error or page error
// happened at any point. It prints the measurements (time to first frame, fps, real-time factor) and writes
// DIR/MODE.png and DIR/MODE.json. Exit code 0 = all checks passed, 1 = a check failed, 2 = bad arguments.

import { chromium } from 'playwright-core';
import { mkdirSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';

const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';

// Flags measured to work on SwiftShader (see shared docs/toolchain.md). Playwright adds --headless, a fresh
// user-data-dir and --no-first-run / --disable-background-networking / --disable-component-update / --disable-sync.
const COMMON_FLAGS = ['--no-sandbox', '--disable-quic'];
const MODE_FLAGS = {
    // No GPU process: wgpu finds no WebGPU adapter and falls back to WebGL2 (on SwiftShader) by itself.
    webgl2: ['--disable-gpu'],
    // WebGPU on SwiftShader's Vulkan. Without the ANGLE/unsafe-SwiftShader pair screenshots come out blank.
    // Playwright's own --enable-features (CDPScreenshotNewSurface, ...) would be overridden by ours, so repeat it.
    webgpu: [
        '--enable-unsafe-webgpu',
        '--enable-features=Vulkan,CDPScreenshotNewSurface',
        '--use-vulkan=swiftshader',
        '--use-webgpu-adapter=swiftshader',
        '--use-angle=swiftshader',
        '--enable-unsafe-swiftshader',
    ],
};

const VIEWPORT = { width: 1280, height: 800 };

function parseArgs(argv) {
    const args = { url: null, mode: null, out: 'target/e2e', timeoutSecs: 180 };
    for (let i = 0; i < argv.length; i++) {
        const next = () => {
            if (i + 1 >= argv.length) usage(`${argv[i]} needs a value`);
            return argv[++i];
        };
        switch (argv[i]) {
            case '--url': args.url = next(); break;
            case '--mode': args.mode = next(); break;
            case '--out': args.out = next(); break;
            case '--timeout-secs': args.timeoutSecs = Number(next()); break;
            case '-h': case '--help': usage(null); break;
            default: usage(`unknown argument ${argv[i]}`);
        }
    }
    if (!args.url) usage('--url is required');
    if (!(args.mode in MODE_FLAGS)) usage(`--mode must be one of ${Object.keys(MODE_FLAGS).join(', ')}`);
    if (!(args.timeoutSecs > 0)) usage('--timeout-secs must be a positive number');
    return args;
}

function usage(problem) {
    if (problem) console.error(`e2e: ${problem}`);
    console.error('usage: node web/e2e.mjs --url URL --mode webgl2|webgpu [--out DIR] [--timeout-secs N]');
    process.exit(problem ? 2 : 0);
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/** A failed check: its message is what the user reads. */
class CheckFailed extends Error {}

function check(condition, message) {
    if (!condition) throw new CheckFailed(message);
}

async function readStatus(page) {
    return page.evaluate(() => window.__containment ?? null);
}

/** The crash/loading area's text if the app shows a crash, else null. */
async function crashText(page) {
    return page.evaluate(() => {
        const el = document.getElementById('loading_text');
        return el && el.classList.contains('crashed') ? el.innerText : null;
    });
}

/** Wait until `pred(status)` holds, failing early on a crash message, a page error or the deadline. */
async function waitForStatus(page, pred, what, timeoutMs, errors) {
    const deadline = Date.now() + timeoutMs;
    let status = null;
    while (Date.now() < deadline) {
        const crash = await crashText(page);
        check(crash === null, `the page shows a crash while waiting for ${what}:\n${crash}`);
        check(errors.page.length === 0, `page error while waiting for ${what}: ${errors.page[0]}`);
        status = await readStatus(page);
        if (status && pred(status)) return status;
        await sleep(100);
    }
    throw new CheckFailed(`timed out after ${timeoutMs / 1000} s waiting for ${what}; last status: ${JSON.stringify(status)}`);
}

/** Count colours in a PNG by decoding it in a blank page (no PNG library needed). */
async function analysePng(browser, pngBuffer) {
    const page = await browser.newPage();
    try {
        return await page.evaluate(async (b64) => {
            const img = new Image();
            img.src = `data:image/png;base64,${b64}`;
            await img.decode();
            const canvas = new OffscreenCanvas(img.width, img.height);
            const ctx = canvas.getContext('2d');
            ctx.drawImage(img, 0, 0);
            const data = ctx.getImageData(0, 0, img.width, img.height).data;
            const counts = new Map();
            for (let i = 0; i < data.length; i += 4) {
                const key = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
                counts.set(key, (counts.get(key) ?? 0) + 1);
            }
            const pixels = data.length / 4;
            const top = Math.max(...counts.values());
            return {
                width: img.width,
                height: img.height,
                distinct_colours: counts.size,
                most_common_colour_fraction: top / pixels,
            };
        }, pngBuffer.toString('base64'));
    } finally {
        await page.close();
    }
}

/** Press Space on the canvas (the app's play/pause shortcut) and wait for `playing` to become `want`. */
async function togglePlaying(page, want, errors) {
    await page.focus('#the_canvas_id');
    await page.keyboard.press('Space');
    return waitForStatus(page, (s) => s.playing === want, `playing = ${want} after pressing Space`, 5000, errors);
}

async function run(args) {
    const outDir = resolve(args.out);
    mkdirSync(outDir, { recursive: true });
    const shotPath = join(outDir, `${args.mode}.png`);
    const errors = { console: [], page: [] };
    const warnings = [];
    const result = { mode: args.mode, url: args.url, ok: false, screenshot: shotPath };

    const browser = await chromium.launch({
        executablePath: CHROMIUM,
        headless: true,
        args: [...COMMON_FLAGS, ...MODE_FLAGS[args.mode]],
        timeout: 60_000,
    });
    try {
        result.browser_version = browser.version();
        const page = await browser.newPage({ viewport: VIEWPORT });
        page.on('console', (msg) => {
            const text = `${msg.text()} (${msg.location().url || 'page'})`;
            if (msg.type() === 'error') errors.console.push(text);
            else if (msg.type() === 'warning') warnings.push(text);
        });
        page.on('pageerror', (err) => errors.page.push(err.stack ?? String(err)));
        page.on('crash', () => errors.page.push('the renderer process crashed'));

        const timeoutMs = args.timeoutSecs * 1000;
        const navStart = Date.now();
        const response = await page.goto(args.url, { waitUntil: 'load', timeout: timeoutMs });
        check(response && response.ok(), `GET ${args.url} gave ${response ? response.status() : 'no response'}`);

        // 1. The app runs: a first frame is drawn and the status object appears.
        let status = await waitForStatus(page, (s) => s.frames > 0, 'the first frame', timeoutMs, errors);
        result.first_frame_wall_ms = Date.now() - navStart;
        result.first_frame_ms = status.first_frame_ms;
        result.backend = status.backend;
        result.adapter = status.adapter;
        check(status.backend === args.mode,
            `the ${args.mode} flag set should render with ${args.mode}, but the app uses '${status.backend}' (${status.adapter})`);
        const loadingLeft = await page.evaluate(() => document.getElementById('loading_text') !== null);
        check(!loadingLeft, 'the loading text is still in the page after the first frame');

        // 2. Simulation time advances (the paper preset starts playing). Nothing has touched the page yet, so
        //    a scrubbed (looking-back) state now is the app pausing itself.
        status = await waitForStatus(page, (s) => (s.playing === true && s.sim_time_secs > 0) || s.scrubbed_time_secs != null,
            'the simulation to be playing with sim time > 0', 60_000, errors);
        check(status.scrubbed_time_secs == null,
            `the app went into history look-back (scrubbed_time_secs = ${status.scrubbed_time_secs}, playing = ${status.playing}) ` +
            `with no input at all: status ${JSON.stringify(status)}`);
        result.first_sim_advance_ms = status.first_sim_advance_ms;
        const t1 = status.sim_time_secs;
        await sleep(3000);
        status = await readStatus(page);
        const t2 = status.sim_time_secs;
        check(t2 > t1, `simulation time did not advance in 3 s of wall time: ${t1} → ${t2} (status ${JSON.stringify(status)})`);
        result.sim_time_advance_secs_per_3s = t2 - t1;

        // 3. Let it run, then read the steady-state numbers the app measures itself.
        await sleep(4000);
        status = await readStatus(page);
        result.fps = status.fps;
        result.shell_fps = status.shell_fps;
        result.real_time_factor = status.real_time_factor;
        result.sim_time_secs = status.sim_time_secs;
        result.followers = status.followers;
        result.digest = status.digest;
        check(status.fps > 0, `fps is ${status.fps}: frames are not being drawn continuously`);
        check(!status.last_error, `the app reports an error: ${status.last_error}`);

        // 4. Screenshot while running; it must not be blank.
        const png = await page.screenshot({ path: shotPath });
        const image = await analysePng(browser, png);
        result.image = image;
        check(image.distinct_colours >= 32 && image.most_common_colour_fraction < 0.98,
            `the screenshot looks blank: ${image.distinct_colours} colours, ` +
            `${(image.most_common_colour_fraction * 100).toFixed(1)} % of pixels one colour (${shotPath})`);

        // 5. Scripted interaction: Space pauses (time stops), Space again resumes (time moves on).
        status = await togglePlaying(page, false, errors);
        const pausedAt = status.sim_time_secs;
        await sleep(1500);
        status = await readStatus(page);
        check(status.sim_time_secs === pausedAt,
            `sim time moved while paused: ${pausedAt} → ${status.sim_time_secs}`);
        status = await togglePlaying(page, true, errors);
        status = await waitForStatus(page, (s) => s.sim_time_secs > pausedAt, 'sim time to move after resuming', 5000, errors);
        result.interaction = `Space paused at t = ${pausedAt.toFixed(3)} s and resumed`;

        // 6. Nothing went wrong along the way.
        const crash = await crashText(page);
        check(crash === null, `the page shows a crash:\n${crash}`);
        check(errors.page.length === 0, `page errors:\n  ${errors.page.join('\n  ')}`);
        check(errors.console.length === 0, `console errors:\n  ${errors.console.join('\n  ')}`);
        result.ok = true;
    } catch (err) {
        result.error = err instanceof CheckFailed ? err.message : (err.stack ?? String(err));
        if (errors.console.length) result.console_errors = errors.console;
        if (errors.page.length) result.page_errors = errors.page;
        try {
            const pages = browser.contexts().flatMap((c) => c.pages());
            if (pages.length) await pages[0].screenshot({ path: shotPath });
        } catch { /* the screenshot of a failure is a bonus */ }
    } finally {
        result.console_warnings = warnings;
        await browser.close();
    }
    writeFileSync(join(outDir, `${args.mode}.json`), JSON.stringify(result, null, 2) + '\n');
    return result;
}

const fmt = (x, digits = 1) => (typeof x === 'number' ? x.toFixed(digits) : String(x));

const args = parseArgs(process.argv.slice(2));
const r = await run(args);
if (r.ok) {
    console.log(`e2e ${r.mode}: PASS (${r.backend}, adapter '${r.adapter}', ${r.browser_version}, software rendering)`);
    console.log(`  first frame ${fmt(r.first_frame_ms, 0)} ms after navigation, sim time > 0 at ${fmt(r.first_sim_advance_ms, 0)} ms`);
    console.log(`  fps ${fmt(r.fps)} (page-side ${fmt(r.shell_fps)}), real-time factor ${fmt(r.real_time_factor, 2)}, ` +
        `sim t = ${fmt(r.sim_time_secs, 2)} s, ${r.followers} followers`);
    console.log(`  ${r.interaction}`);
    console.log(`  screenshot ${r.screenshot} (${r.image.distinct_colours} colours)`);
    if (r.console_warnings.length) console.log(`  ${r.console_warnings.length} console warning(s), see ${args.mode}.json`);
    process.exit(0);
} else {
    console.error(`e2e ${r.mode}: FAIL: ${r.error}`);
    console.error(`  screenshot (if any): ${r.screenshot}; details: ${join(resolve(args.out), `${args.mode}.json`)}`);
    process.exit(1);
}
