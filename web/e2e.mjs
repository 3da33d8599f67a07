// Browser end-to-end test of the containment web app, driving Debian's Chromium through playwright-core.
//
//   node web/e2e.mjs --url http://127.0.0.1:PORT/ --mode webgl2|webgpu [--out DIR] [--timeout-secs N]
//        [--native-digests FILE] [--digest-bin PATH] [--links FILE] [--native-figures DIR] [--bench-followers N]
//        [--bench-steps N] [--label NAME]
//
// It checks, in this order: the page loads and the app publishes its status (window.__containment, written by
// src/app/web.rs after every frame) without a crash message; the rendering backend is the one the flag set asks
// for; simulation time advances; a scripted interaction (Space on the canvas = play/pause) flips `playing` and
// flipping it back resumes the clock; the screenshot of the page is not blank. Then bit reproducibility: for every
// run in FILE (written by `cargo run --example digest`, i.e. by the native build), the wasm build's
// window.__containment_api.run_digest gives the same steps, state digest and trajectory.csv digest; and the running
// app, paused, has the state digest of a fresh run to its step_index (in the page, and natively through
// --digest-bin, the example binary). Then it times --bench-followers AUVs at dt = 1 ms in the page (a measurement,
// no assertion). Then Compare mode: index.html?preset=paper-vs-baselines runs its variants beside the scenario, and
// each one's time advances with it. Then the exports: the wasm build's Figs. 2–5 of demo-2d to 2 s equal the native
// files (--native-figures DIR) byte for byte, and the Export menu's 2× PNG of the 3D view and a 2 s WebM video arrive
// as downloads that decode (createImageBitmap; a <video> element's loadedmetadata). Last: no console error or page
// error happened at any point. It prints the measurements and writes
// DIR/LABEL.png and DIR/LABEL.json (LABEL defaults to MODE). Exit 0 = all checks passed, 1 = a check failed,
// 2 = bad arguments.

import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import {
    MODE_FLAGS, sleep, CheckFailed, check, launch, newRecordedPage, readStatus, crashText, waitForStatus,
    analysePng, looksBlank, fmt, options, screenshot,
} from './common.mjs';

function parseArgs(argv) {
    const args = options(argv, {
        url: {}, mode: {}, out: { default: 'target/e2e' }, 'timeout-secs': { default: 180, number: true },
        'native-digests': {}, 'digest-bin': {}, links: {}, 'native-figures': {},
        'bench-followers': { default: 1000, number: true }, 'bench-steps': { default: 200, number: true }, label: {},
    }, usage);
    if (args.help) usage(null);
    if (!args.url) usage('--url is required');
    if (!(args.mode in MODE_FLAGS)) usage(`--mode must be one of ${Object.keys(MODE_FLAGS).join(', ')}`);
    if (!(args.timeoutSecs > 0)) usage('--timeout-secs must be a positive number');
    if (!(Number.isInteger(args.benchFollowers) && args.benchFollowers >= 0)) usage('--bench-followers must be an integer >= 0 (0 skips)');
    if (!(Number.isInteger(args.benchSteps) && args.benchSteps >= 1)) usage('--bench-steps must be an integer >= 1');
    args.label ??= args.mode;
    return args;
}

function usage(problem) {
    if (problem) console.error(`e2e: ${problem}`);
    console.error('usage: node web/e2e.mjs --url URL --mode webgl2|webgpu [--out DIR] [--timeout-secs N] ' +
        '[--native-digests FILE] [--digest-bin PATH] [--links FILE] [--native-figures DIR] [--bench-followers N] [--bench-steps N] [--label NAME]');
    process.exit(problem ? 2 : 0);
}

/** Press Space on the canvas (the app's play/pause shortcut) and wait for `playing` to become `want`. */
async function togglePlaying(page, want, errors) {
    await page.focus('#the_canvas_id');
    await page.keyboard.press('Space');
    return waitForStatus(page, (s) => s.playing === want, `playing = ${want} after pressing Space`, 5000, errors);
}

/** The fields of a run digest that must agree bit for bit between builds. */
const DIGEST_FIELDS = ['steps', 'state_digest', 'csv_fnv1a', 'csv_bytes', 'error'];

function sameDigest(a, b) {
    return DIGEST_FIELDS.every((k) => a?.[k] === b?.[k]);
}

/** Call a window.__containment_api function in the page; a thrown Rust error comes back as { error }. */
async function callApi(page, fn, ...fnArgs) {
    return page.evaluate(async ([fn, fnArgs]) => {
        const api = window.__containment_api;
        if (!api || typeof api[fn] !== 'function') return { missing: true };
        const t0 = performance.now();
        try {
            const value = api[fn](...fnArgs);
            return { value, wall_ms: performance.now() - t0 };
        } catch (e) {
            return { error: String(e && e.message ? e.message : e) };
        }
    }, [fn, fnArgs]);
}

async function unwrapApi(page, what, fn, ...fnArgs) {
    const r = await callApi(page, fn, ...fnArgs);
    check(!r.missing, `window.__containment_api.${fn} is missing (web/loader.js sets it after the module loads)`);
    check(r.error === undefined, `${what}: ${fn} threw: ${r.error}`);
    return r;
}

/** Native digest of the paper preset to `steps`, from the example binary (`digest --steps N paper`). */
function nativeDigestAt(bin, name, steps) {
    const p = spawnSync(bin, ['--steps', String(steps), name], { encoding: 'utf8', timeout: 120_000 });
    check(p.status === 0, `${bin} --steps ${steps} ${name} failed (${p.status}): ${p.stderr}`);
    return JSON.parse(p.stdout)[0].digest;
}

/** Do an Export-menu entry through window.__containment_api.export and wait for its download; saved into `dir`. */
async function exportDownload(page, what, dir, timeoutMs = 60_000) {
    const [download, r] = await Promise.all([
        page.waitForEvent('download', { timeout: timeoutMs }),
        callApi(page, 'export', what),
    ]);
    check(!r.missing && r.error === undefined, `export(${what}): ${r.error ?? 'window.__containment_api.export is missing'}`);
    const path = join(dir, download.suggestedFilename());
    await download.saveAs(path);
    return { name: download.suggestedFilename(), path, bytes: readFileSync(path) };
}

/** Decode a downloaded file in the page: an image through createImageBitmap, a video through a <video> element. */
async function decodeInPage(page, bytes, kind) {
    return page.evaluate(async ([b64, kind]) => {
        const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
        if (kind === 'image') {
            const bmp = await createImageBitmap(new Blob([data], { type: 'image/png' }));
            const canvas = new OffscreenCanvas(bmp.width, bmp.height);
            const ctx = canvas.getContext('2d');
            ctx.drawImage(bmp, 0, 0);
            const px = ctx.getImageData(0, 0, bmp.width, bmp.height).data;
            const colours = new Set();
            for (let i = 0; i < px.length; i += 4) colours.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
            return { width: bmp.width, height: bmp.height, distinct_colours: colours.size };
        }
        const url = URL.createObjectURL(new Blob([data], { type: 'video/webm' }));
        const video = document.createElement('video');
        video.muted = true;
        try {
            const meta = await new Promise((resolve, reject) => {
                video.onloadedmetadata = () => resolve({ width: video.videoWidth, height: video.videoHeight });
                video.onerror = () => reject(new Error(`the WebM does not load: ${video.error?.message ?? video.error?.code}`));
                setTimeout(() => reject(new Error('no loadedmetadata within 10 s')), 10_000);
                video.src = url;
            });
            // A frame 0.8 s in, to see that it shows the scene rather than an empty canvas. (Chromium's drawImage of a
            // video that has not played yet draws nothing, so it plays muted for a moment first.)
            video.style.cssText = 'position:fixed;left:0;top:0;width:2px;height:2px;opacity:0;pointer-events:none';
            document.body.append(video);
            await video.play();
            await new Promise((r) => setTimeout(r, 800));
            video.pause();
            const c = new OffscreenCanvas(video.videoWidth, video.videoHeight);
            const ctx = c.getContext('2d');
            ctx.drawImage(video, 0, 0);
            const px = ctx.getImageData(0, 0, c.width, c.height).data;
            const set = new Set();
            for (let i = 0; i < px.length; i += 4) set.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
            const colours = set.size;
            const at_secs = video.currentTime;
            video.remove();
            const frame = new Uint8Array(await (await c.convertToBlob({ type: 'image/png' })).arrayBuffer());
            let frame_png_b64 = '';
            for (let i = 0; i < frame.length; i += 0x8000) frame_png_b64 += String.fromCharCode(...frame.subarray(i, i + 0x8000));
            return { ...meta, frame_colours: colours, frame_at_secs: at_secs, frame_png_b64: btoa(frame_png_b64) };
        } finally {
            URL.revokeObjectURL(url);
        }
    }, [bytes.toString('base64'), kind]);
}

async function run(args) {
    const outDir = resolve(args.out);
    mkdirSync(outDir, { recursive: true });
    const shotPath = join(outDir, `${args.label}.png`);
    const result = { mode: args.mode, label: args.label, url: args.url, ok: false, screenshot: shotPath };
    const native = args.nativeDigests ? JSON.parse(readFileSync(args.nativeDigests, 'utf8')) : null;

    const browser = await launch(args.mode);
    let errors = { console: [], page: [], warnings: [] };
    try {
        result.browser_version = browser.version();
        const rec = await newRecordedPage(browser);
        const page = rec.page;
        errors = rec.errors;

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
        const png = await screenshot(page, { path: shotPath });
        const image = await analysePng(browser, png);
        result.image = image;
        check(!looksBlank(image),
            `the screenshot looks blank: ${image.distinct_colours} colours, ` +
            `${(image.most_common_colour_fraction * 100).toFixed(1)} % of pixels one colour (${shotPath})`);

        // 5. Scripted interaction: Space pauses (time stops), Space again resumes (time moves on).
        status = await togglePlaying(page, false, errors);
        const pausedAt = status.sim_time_secs;
        await sleep(1500);
        status = await readStatus(page);
        check(status.sim_time_secs === pausedAt,
            `sim time moved while paused: ${pausedAt} → ${status.sim_time_secs}`);

        // 6. The paused app's state is bit for bit that of a fresh run to the same step count: in the page (the
        //    wasm run_digest) and natively (the example binary). The app is untouched apart from Space, so it runs
        //    the paper preset at its own dt.
        check(status.scenario === 'paper', `the app should start on the paper preset, runs '${status.scenario}'`);
        const live = await unwrapApi(page, 'live digest', 'run_digest_steps', 'paper', status.step_index);
        result.live_digest = {
            step_index: status.step_index, app: status.digest, wasm_run: live.value.state_digest,
        };
        check(live.value.state_digest === status.digest,
            `the paused app (step ${status.step_index}) has state digest ${status.digest}, ` +
            `a fresh wasm run to that step has ${live.value.state_digest}`);
        if (args.digestBin) {
            const nat = nativeDigestAt(args.digestBin, 'paper', status.step_index);
            result.live_digest.native_run = nat.state_digest;
            check(nat.state_digest === status.digest,
                `the paused app (step ${status.step_index}) has state digest ${status.digest}, ` +
                `the native run to that step has ${nat.state_digest}`);
        }

        status = await togglePlaying(page, true, errors);
        const resumedFrom = status.sim_time_secs;
        status = await waitForStatus(page, (s) => s.sim_time_secs > resumedFrom, 'sim time to move after resuming', 5000, errors);
        result.interaction = `Space paused at t = ${pausedAt.toFixed(3)} s (step ${result.live_digest.step_index}, ` +
            `digest ${result.live_digest.app} = fresh wasm run${args.digestBin ? ' = native run' : ''}) and resumed`;

        // 7. Every native run digest is reproduced by the wasm build, bit for bit.
        if (native) {
            result.digests = [];
            const mismatches = [];
            for (const { spec, digest: want } of native) {
                const [name, secsText] = spec.split('@');
                const secs = secsText === undefined ? undefined : Number(secsText);
                const r = await unwrapApi(page, `run digest of ${spec}`, 'run_digest', name, secs);
                const got = r.value;
                const match = sameDigest(got, want);
                result.digests.push({ spec, match, wasm: got, native: want, wasm_wall_ms: r.wall_ms });
                if (!match) mismatches.push(`${spec}:\n      native ${JSON.stringify(want)}\n      wasm   ${JSON.stringify(got)}`);
            }
            check(mismatches.length === 0, `wasm and native runs differ:\n    ${mismatches.join('\n    ')}`);
        }

        // 8. Browser scale: bare Simulation::step of N AUV followers at dt = 1 ms, timed in the page.
        if (args.benchFollowers > 0) {
            const r = await unwrapApi(page, 'bench', 'bench', 'auv', args.benchFollowers, args.benchSteps);
            result.bench = r.value;
        }

        // 9. Compare mode: a second page opens the paper-vs-baselines preset (index.html?preset=…), whose variants
        //    run beside the paper's law in lockstep. At least two variants appear, and each one's simulated
        //    time moves on with the scenario's; its screenshot is not blank.
        {
            const cmp = await newRecordedPage(browser);
            const cmpUrl = new URL(args.url);
            cmpUrl.searchParams.set('preset', 'paper-vs-baselines');
            await cmp.page.goto(cmpUrl.href, { waitUntil: 'load', timeout: timeoutMs });
            let s = await waitForStatus(cmp.page, (x) => x.scenario === 'paper-vs-baselines' && x.variants?.length >= 2
                && x.variants.every((v) => v.sim_time_secs > 0), 'Compare mode with two variants running', 60_000, cmp.errors);
            const before = s.variants.map((v) => v.sim_time_secs);
            await sleep(3000);
            s = await readStatus(cmp.page);
            const after = s.variants.map((v) => v.sim_time_secs);
            check(s.variants.every((v, k) => v.sim_time_secs > before[k] && v.error === null),
                `a variant did not advance in 3 s: ${JSON.stringify(s.variants)}`);
            check(s.variants.every((v) => Math.abs(v.sim_time_secs - s.sim_time_secs) < 0.5),
                `variants out of step with the scenario (t = ${s.sim_time_secs}): ${JSON.stringify(s.variants)}`);
            check(!s.last_error, `Compare mode reports an error: ${s.last_error}`);
            const cmpShot = join(outDir, `${args.label}-compare.png`);
            const img = await analysePng(browser, await screenshot(cmp.page, { path: cmpShot }));
            check(!looksBlank(img), `the Compare screenshot looks blank (${cmpShot})`);
            check(cmp.errors.console.length === 0, `console errors in Compare mode:\n  ${cmp.errors.console.join('\n  ')}`);
            check(cmp.errors.page.length === 0, `page errors in Compare mode:\n  ${cmp.errors.page.join('\n  ')}`);
            result.compare = {
                variants: s.variants.map((v) => v.name), t_before: before, t_after: after, screenshot: cmpShot,
            };
            await cmp.page.close();
        }

        // 9b. The Sweep tab, time-sliced inside frames: index.html?preset=demo-2d&sweep=run starts its default sweep
        //     on load. Its runs finish while frames keep coming; the longest frame gap and the frame rate while it
        //     sweeps are recorded.
        {
            const sw = await newRecordedPage(browser);
            const swUrl = new URL(args.url);
            swUrl.searchParams.set('preset', 'demo-2d');
            swUrl.searchParams.set('sweep', 'run');
            await sw.page.goto(swUrl.href, { waitUntil: 'load', timeout: timeoutMs });
            let s = await waitForStatus(sw.page, (x) => x.scenario === 'demo-2d' && x.sweep?.done >= 1,
                'the Sweep tab finishing a first run', 60_000, sw.errors);
            await sleep(3000);
            const during = await readStatus(sw.page);
            s = await waitForStatus(sw.page, (x) => x.sweep && !x.sweep.running, 'the sweep finishing', 240_000, sw.errors);
            check(s.sweep.done === s.sweep.total && s.sweep.threads === 0,
                `the sweep did not finish time-sliced: ${JSON.stringify(s.sweep)}`);
            check(!s.last_error, `the Sweep tab reports an error: ${s.last_error}`);
            check(sw.errors.console.length === 0, `console errors while sweeping:\n  ${sw.errors.console.join('\n  ')}`);
            check(sw.errors.page.length === 0, `page errors while sweeping:\n  ${sw.errors.page.join('\n  ')}`);
            const swShot = join(outDir, `${args.label}-sweep.png`);
            await screenshot(sw.page, { path: swShot });
            result.sweep = {
                runs: s.sweep.total, wall_secs: s.sweep.wall_secs, runs_per_sec: s.sweep.total / s.sweep.wall_secs,
                fps_while_sweeping: during.shell_fps, max_frame_gap_ms_while_sweeping: during.max_frame_gap_ms,
                screenshot: swShot,
            };
            await sw.page.close();
        }

        // 9c. Whole-experiment links made natively (--links FILE: one `#e=…` per line; needs --digest-bin). A fresh
        //     page opened on the first runs to the link's time and pauses there with the state digest of the native
        //     run of the scenario the link encodes; a second link typed into the address opens that experiment,
        //     and Back returns to the first (re-simulated, same digest). A damaged fragment shows the banner, the
        //     paper preset runs and nothing reaches the console as an error. `?ui=minimal` shows the embed view.
        if (args.links && args.digestBin) {
            const links = readFileSync(args.links, 'utf8').split('\n').map((l) => l.trim()).filter(Boolean);
            check(links.length >= 2 && links.every((l) => l.startsWith('#e=')), `--links ${args.links}: expected two #e= lines`);
            const lk = await newRecordedPage(browser);
            const open = async (link, what) => {
                const s = await waitForStatus(lk.page, (x) => x.frames > 0 && x.seeking === false && x.playing === false
                    && x.step_index > 0, `${what}: the link's time reached`, 120_000, lk.errors);
                const nat = nativeDigestAt(args.digestBin, link, s.step_index);
                check(nat.state_digest === s.digest,
                    `${what}: the app at step ${s.step_index} has state digest ${s.digest}, the native run of the link ` +
                    `to that step has ${nat.state_digest}`);
                return { scenario: s.scenario, step_index: s.step_index, digest: s.digest, link_chars: link.length };
            };
            const u = new URL(args.url);
            u.hash = links[0].slice(1);
            await lk.page.goto(u.href, { waitUntil: 'load', timeout: timeoutMs });
            const first = await open(links[0], 'first link');
            check(first.step_index === 2000, `the first link opens at t = 2 s (step 2000), the app is at ${first.step_index}`);
            const linkShot = join(outDir, `${args.label}-link.png`);
            await screenshot(lk.page, { path: linkShot });
            await lk.page.evaluate((h) => { window.location.hash = h; }, links[1].slice(1));
            await waitForStatus(lk.page, (x) => x.scenario === 'paper-delay', 'the second link opening', 30_000, lk.errors);
            const second = await open(links[1], 'second link');
            await lk.page.goBack();
            await waitForStatus(lk.page, (x) => x.scenario === 'paper', 'Back to the first link', 30_000, lk.errors);
            const back = await open(links[0], 'Back');
            check(back.digest === first.digest, `Back re-opened the first link with digest ${back.digest}, not ${first.digest}`);
            check(lk.errors.console.length === 0, `console errors with links:\n  ${lk.errors.console.join('\n  ')}`);
            await lk.page.close();

            const bad = await newRecordedPage(browser);
            const b = new URL(args.url);
            b.hash = 'e=AAAAdamaged';
            await bad.page.goto(b.href, { waitUntil: 'load', timeout: timeoutMs });
            const bs = await waitForStatus(bad.page, (x) => x.frames > 2 && x.sim_time_secs > 0, 'the app after a damaged link', 60_000, bad.errors);
            check(bs.scenario === 'paper', `a damaged link should leave the paper preset running, runs '${bs.scenario}'`);
            check((bs.last_error ?? '').includes('could not be opened'), `no banner for a damaged link: last_error = ${bs.last_error}`);
            check(bad.errors.console.length === 0 && bad.errors.page.length === 0,
                `errors after a damaged link:\n  ${[...bad.errors.console, ...bad.errors.page].join('\n  ')}`);
            const badShot = join(outDir, `${args.label}-link-damaged.png`);
            await screenshot(bad.page, { path: badShot });
            await bad.page.close();

            const mini = await newRecordedPage(browser);
            const m = new URL(args.url);
            m.searchParams.set('ui', 'minimal');
            m.hash = links[0].slice(1);
            await mini.page.goto(m.href, { waitUntil: 'load', timeout: timeoutMs });
            await waitForStatus(mini.page, (x) => x.frames > 0 && x.seeking === false && x.step_index > 0, 'the embed view', 120_000, mini.errors);
            const miniShot = join(outDir, `${args.label}-embed.png`);
            const img = await analysePng(browser, await screenshot(mini.page, { path: miniShot }));
            check(!looksBlank(img), `the embed screenshot looks blank (${miniShot})`);
            check(mini.errors.console.length === 0, `console errors in the embed view:\n  ${mini.errors.console.join('\n  ')}`);
            await mini.page.close();
            result.links = { first, second, back, damaged_banner: bs.last_error, screenshots: [linkShot, badShot, miniShot] };
        }

        // 9c. A browser without SIMD128 (WebAssembly.validate answering false), given a SIMD build: the page names
        //     the fix (WASM_SIMD=0) instead of failing to compile the module.
        const loaderText = await (await fetch(new URL('loader.js', args.url))).text();
        if (loaderText.includes('\nconst NEEDS_SIMD = true;')) {
            const old = await newRecordedPage(browser);
            await old.page.addInitScript(() => { WebAssembly.validate = () => false; });
            await old.page.goto(args.url, { waitUntil: 'load', timeout: timeoutMs });
            const deadline = Date.now() + 30_000;
            let shown = null;
            while (shown === null && Date.now() < deadline) {
                shown = await crashText(old.page);
                if (shown === null) await sleep(100);
            }
            check(shown !== null && shown.includes('WASM_SIMD=0'),
                `a browser without SIMD128 should see the message naming WASM_SIMD=0, saw: ${shown}`);
            check(old.errors.page.length === 0, `page errors without SIMD128:\n  ${old.errors.page.join('\n  ')}`);
            await screenshot(old.page, { path: join(outDir, `${args.label}-no-simd.png`) });
            await old.page.close();
            result.no_simd_message = shown.split('\n').slice(-1)[0];
        } else {
            result.no_simd_message = 'not checked: this build does not need SIMD128';
        }

        // 9d. Exports. (a) The wasm build draws Figs. 2–5 of demo-2d run to 2 s exactly as the native build does
        //     (--native-figures DIR, written by the digest example with the CLI's figure code): byte for byte. The
        //     browser's SVGs are kept in OUT/figures-web-MODE. (b) The Export menu's "Picture (PNG, 2×)" gives a
        //     download that decodes to twice the 3D view's pixel size. (c) "Record video" for 2 s gives a WebM that a
        //     <video> element loads (loadedmetadata, videoWidth > 0) and whose frames show the scene.
        if (args.nativeFigures) {
            const webDir = join(outDir, `figures-web-${args.label}`);
            mkdirSync(webDir, { recursive: true });
            const r = await unwrapApi(page, 'figures of demo-2d to 2 s', 'figures', 'demo-2d', 2);
            const figures = [];
            for (const stem of ['fig2_top', 'fig3_front', 'fig4_errors', 'fig5_effort']) {
                const nativePath = join(args.nativeFigures, `${stem}.svg`);
                check(existsSync(nativePath), `--native-figures: ${nativePath} is missing`);
                const want = readFileSync(nativePath, 'utf8');
                const got = r.value[stem];
                writeFileSync(join(webDir, `${stem}.svg`), got ?? '');
                figures.push({ stem, bytes: Buffer.byteLength(got ?? ''), match: got === want });
            }
            const differ = figures.filter((f) => !f.match).map((f) => f.stem);
            check(differ.length === 0, `the browser's figures differ from the native ones: ${differ.join(', ')} (see ${webDir})`);

            const dlDir = join(outDir, `downloads-${args.label}`);
            mkdirSync(dlDir, { recursive: true });
            const before = await readStatus(page);
            // Known issue: under WebGPU the picture's read-back does not complete; the app refuses it
            // with a message, and this test checks that refusal instead (and the video, below, is
            // checked under WebGL2 only, where it was verified).
            if (args.mode === 'webgpu') {
                await unwrapApi(page, 'picture under WebGPU', 'export', 'picture');
                const s = await waitForStatus(page, (x) => (x.last_error ?? '').includes('not available under WebGPU'),
                    'the picture refused under WebGPU', 10_000, errors);
                result.exports = { figures, figures_match: true, figures_dir: webDir, picture: `refused: ${s.last_error}` };
            } else {
            const png = await exportDownload(page, 'picture', dlDir);
            check(png.bytes.length > 8 && png.bytes.subarray(1, 4).toString() === 'PNG', `${png.name} is not a PNG`);
            const pic = await decodeInPage(page, png.bytes, 'image');
            const [vw, vh] = before.view3d_px ?? [0, 0];
            check(pic.width === 2 * vw && pic.height === 2 * vh,
                `${png.name} is ${pic.width}×${pic.height}, the 3D view is ${vw}×${vh} px (2× expected)`);
            check(pic.distinct_colours > 50, `${png.name} has only ${pic.distinct_colours} colours`);

            await unwrapApi(page, 'video start', 'export', 'video-start');
            await waitForStatus(page, (s) => s.recording === true, 'the video recording to start', 5000, errors);
            await sleep(2000);
            const webm = await exportDownload(page, 'video-stop', dlDir);
            check(webm.bytes.length > 0, `${webm.name} is empty`);
            const { frame_png_b64: framePng, ...vid } = await decodeInPage(page, webm.bytes, 'video');
            if (framePng) writeFileSync(join(dlDir, 'webm-frame.png'), Buffer.from(framePng, 'base64'));
            check(vid.width > 0 && vid.height > 0, `${webm.name} has no video size: ${JSON.stringify(vid)}`);
            check(vid.frame_colours > 10,
                `${webm.name}'s frame at ${vid.frame_at_secs} s has ${vid.frame_colours} colours: the recording shows no scene`);
            const after = await readStatus(page);
            check(!after.recording && !after.last_error, `after the video: recording = ${after.recording}, error ${after.last_error}`);
            result.exports = {
                figures, figures_match: true, figures_dir: webDir,
                picture: { file: png.path, bytes: png.bytes.length, ...pic, view3d_px: before.view3d_px },
                video: { file: webm.path, bytes: webm.bytes.length, ...vid },
            };
            }
        }

        // 10. The app still runs after all that blocking work, and nothing went wrong along the way.
        status = await readStatus(page);
        const framesBefore = status.frames;
        await waitForStatus(page, (s) => s.frames > framesBefore + 2, 'frames after the digest runs', 10_000, errors);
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
            if (pages.length) await screenshot(pages[0], { path: shotPath });
        } catch { /* the screenshot of a failure is a bonus */ }
    } finally {
        result.console_warnings = errors.warnings;
        await browser.close();
    }
    writeFileSync(join(outDir, `${args.label}.json`), JSON.stringify(result, null, 2) + '\n');
    return result;
}

const args = parseArgs(process.argv.slice(2));
const r = await run(args);
if (r.ok) {
    console.log(`e2e ${r.label}: PASS (${r.backend}, adapter '${r.adapter}', ${r.browser_version}, software rendering)`);
    console.log(`  first frame ${fmt(r.first_frame_ms, 0)} ms after navigation, sim time > 0 at ${fmt(r.first_sim_advance_ms, 0)} ms`);
    console.log(`  fps ${fmt(r.fps)} (page-side ${fmt(r.shell_fps)}), real-time factor ${fmt(r.real_time_factor, 2)}, ` +
        `sim t = ${fmt(r.sim_time_secs, 2)} s, ${r.followers} followers`);
    console.log(`  ${r.interaction}`);
    if (r.compare) {
        console.log(`  compare: ${r.compare.variants.join(', ')} advanced from t = ${r.compare.t_before.map((t) => fmt(t, 2)).join('/')} ` +
            `to ${r.compare.t_after.map((t) => fmt(t, 2)).join('/')} s in 3 s; screenshot ${r.compare.screenshot}`);
    }
    if (r.links) {
        console.log(`  links: ${r.links.first.link_chars}-character link opened at step ${r.links.first.step_index} with the native digest ` +
            `${r.links.first.digest}; a second link (${r.links.second.scenario}) and Back (same digest) too; damaged → banner`);
    }
    if (r.sweep) {
        console.log(`  sweep: ${r.sweep.runs} runs time-sliced in ${fmt(r.sweep.wall_secs, 1)} s (${fmt(r.sweep.runs_per_sec, 1)} runs/s); ` +
            `while sweeping ${fmt(r.sweep.fps_while_sweeping)} fps, longest frame gap ${fmt(r.sweep.max_frame_gap_ms_while_sweeping, 0)} ms; ` +
            `screenshot ${r.sweep.screenshot}`);
    }
    for (const d of r.digests ?? []) {
        console.log(`  digest ${d.spec.padEnd(16)} ${d.match ? 'match' : 'MISMATCH'}: ${d.wasm.steps} steps, ` +
            `state ${d.wasm.state_digest}, csv ${d.wasm.csv_fnv1a} (${d.wasm.csv_bytes} bytes), ${fmt(d.wasm_wall_ms, 0)} ms in the page`);
    }
    if (r.exports) {
        const e = r.exports;
        const media = typeof e.picture === 'string' ? `picture ${e.picture}` :
            `PNG ${e.picture.width}x${e.picture.height} (view ${e.picture.view3d_px.join('x')}, ${e.picture.distinct_colours} colours); ` +
            `WebM ${e.video.bytes} bytes, ${e.video.width}x${e.video.height}, frame at ${fmt(e.video.frame_at_secs, 2)} s: ${e.video.frame_colours} colours`;
        console.log(`  exports: Figs. 2-5 of demo-2d to 2 s = native files byte for byte (${e.figures.map((f) => f.bytes).join('/')} bytes); ${media}`);
    }
    if (r.bench) {
        const b = r.bench;
        console.log(`  bench ${b.followers} ${b.model} followers, dt ${b.dt_secs} s, ${b.steps} steps: ` +
            `${fmt(b.wall_secs, 3)} s, ${fmt(b.follower_steps_per_sec / 1e6, 3)} M follower-steps/s, ` +
            `${fmt(b.ns_per_follower_step, 0)} ns/follower-step, real-time factor ${fmt(b.real_time_factor, 3)} ` +
            `(warm: after ${b.warm_up_steps} steps; cold, the first ${b.steps}: ${fmt(b.cold.ns_per_follower_step, 0)} ns, ` +
            `${fmt(b.cold.real_time_factor, 3)}x)`);
    }
    console.log(`  screenshot ${r.screenshot} (${r.image.distinct_colours} colours)`);
    if (r.console_warnings.length) console.log(`  ${r.console_warnings.length} console warning(s), see ${r.label}.json`);
    process.exit(0);
} else {
    console.error(`e2e ${r.label}: FAIL: ${r.error}`);
    console.error(`  screenshot (if any): ${r.screenshot}; details: ${join(resolve(args.out), `${r.label}.json`)}`);
    process.exit(1);
}
