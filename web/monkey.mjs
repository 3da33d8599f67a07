// Monkey test of the web app: seeded random clicks, drags (orbit/pan in the 3D view, sliders, panel edges),
// wheel turns, key presses, typed junk and bursts of pointer/wheel events over the whole viewport, side panels and
// menus included.
//
//   node web/monkey.mjs --url http://127.0.0.1:PORT/ --mode webgl2|webgpu [--seed N] [--monkey-secs S] [--out DIR]
//
// The seed is printed; `--seed N` replays the same action sequence (the app's own timing still varies, so a replay
// is close, not exact). Afterwards it checks: no console error, page error or crash message at any point; the app
// still publishes its status (frames advance); after bringing it back to playing (Escape to leave menus and text
// fields, then Space, or the Play button if it is looking back in history, Reset if it stopped on an error) simulation
// time advances; the screenshot is not blank. Writes DIR/monkey-MODE.json (result and the last actions) and
// DIR/monkey-MODE.png. Exit 0 = pass, 1 = a check failed, 2 = bad arguments.

import { mkdirSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import {
    MODE_FLAGS, VIEWPORT, sleep, CheckFailed, check, launch, newRecordedPage, readStatus, crashText, waitForStatus,
    analysePng, looksBlank, fmt, options,
} from './common.mjs';

function parseArgs(argv) {
    const args = options(argv, {
        url: {}, mode: {}, out: { default: 'target/e2e' }, seed: { number: true }, 'monkey-secs': { default: 120, number: true },
    }, usage);
    if (args.help) usage(null);
    args.secs = args.monkeySecs;
    if (!args.url) usage('--url is required');
    if (!(args.mode in MODE_FLAGS)) usage(`--mode must be one of ${Object.keys(MODE_FLAGS).join(', ')}`);
    if (!(args.secs > 0)) usage('--monkey-secs must be a positive number');
    if (args.seed === null) args.seed = (Date.now() ^ (process.pid << 16)) >>> 0;
    if (!(Number.isInteger(args.seed) && args.seed >= 0 && args.seed < 2 ** 32)) usage('--seed must be an integer in [0, 2^32)');
    return args;
}

function usage(problem) {
    if (problem) console.error(`monkey: ${problem}`);
    console.error('usage: node web/monkey.mjs --url URL --mode webgl2|webgpu [--seed N] [--monkey-secs S] [--out DIR]');
    process.exit(problem ? 2 : 0);
}

/** mulberry32: a tiny seeded PRNG, uniform in [0, 1). */
function prng(seed) {
    let a = seed >>> 0;
    return () => {
        a = (a + 0x6d2b79f5) >>> 0;
        let t = a;
        t = Math.imul(t ^ (t >>> 15), t | 1);
        t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
        return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
    };
}

const KEYS = [
    'Space', 'Space', 'Escape', 'Escape', 'Tab', 'Shift+Tab', 'Enter', 'Enter', 'ArrowLeft', 'ArrowRight', 'ArrowUp',
    'ArrowDown', 'Backspace', 'Delete', 'Home', 'End', 'PageUp', 'PageDown', 'Shift+ArrowLeft',
    ...'abcdefghijklmnopqrstuvwxyz0123456789'.split(''), 'Minus', 'Period', 'Comma', 'Shift+Equal',
];
// `KeyboardEvent.key` values for the bursts (eframe reads `key`).
const BURST_KEYS = [' ', 'Escape', 'Tab', 'Enter', 'ArrowLeft', 'ArrowRight', 'ArrowUp', 'ArrowDown', 'Backspace', 'a', 'z', '1', '-'];
// Junk for text and number fields: out-of-range, non-finite and malformed numbers.
const JUNK = ['0', '-1', '1e9', '1e309', '-0', 'nan', 'inf', '-inf', '0.000001', '999999', '1.2.3', 'abc', '', ' ', '1e-320', '42'];

/** A random action of the monkey; `r` is the PRNG. Returns a plain description (the replay log). */
function randomAction(r) {
    const { width: w, height: h } = VIEWPORT;
    const pick = (xs) => xs[Math.floor(r() * xs.length)];
    const point = () => {
        // Bias towards the parts with controls: the side panel, the top bar, the scrubber and the 3D view.
        const zone = r();
        if (zone < 0.35) return [r() * w, r() * h];
        if (zone < 0.6) return [r() * 420, 30 + r() * (h - 60)];
        if (zone < 0.75) return [r() * w, r() * 40];
        if (zone < 0.85) return [r() * w, h - 40 + r() * 40];
        return [420 + r() * (w - 420), 40 + r() * (h * 0.5)];
    };
    const round = ([x, y]) => [Math.round(x), Math.round(y)];
    const kind = r();
    if (kind < 0.2) {
        const b = r();
        return {
            do: 'click', at: round(point()),
            button: b < 0.85 ? 'left' : b < 0.95 ? 'right' : 'middle',
            clicks: r() < 0.1 ? 2 : 1,
        };
    }
    if (kind < 0.35) {
        const from = round(point());
        const b = r();
        return {
            do: 'drag', from,
            to: round([from[0] + (r() - 0.5) * 600, from[1] + (r() - 0.5) * 400]),
            button: b < 0.7 ? 'left' : b < 0.9 ? 'right' : 'middle',
            steps: 2 + Math.floor(r() * 5),
        };
    }
    if (kind < 0.42) {
        return { do: 'wheel', at: round(point()), dx: r() < 0.2 ? Math.round((r() - 0.5) * 400) : 0, dy: Math.round((r() - 0.5) * 1000) };
    }
    if (kind < 0.55) return { do: 'key', key: pick(KEYS) };
    if (kind < 0.62) return { do: 'type', text: pick(JUNK) };
    // A burst: many pointer and wheel events within one frame, as a fast hand makes (real input above waits for
    // the page to take each event, about one frame each on a loaded machine; a burst gets many more in).
    const events = [];
    let [x, y] = round(point());
    let down = null;
    for (let i = 0, n = 10 + Math.floor(r() * 50); i < n; i++) {
        const e = r();
        x = clamp(Math.round(x + (r() - 0.5) * 120), 0, w - 1);
        y = clamp(Math.round(y + (r() - 0.5) * 120), 0, h - 1);
        if (e < 0.08) events.push(['key', BURST_KEYS[Math.floor(r() * BURST_KEYS.length)]]);
        else if (e < 0.55) events.push(['move', x, y]);
        else if (e < 0.75 && down === null) { down = r() < 0.8 ? 0 : 2; events.push(['down', x, y, down]); }
        else if (e < 0.9 && down !== null) { events.push(['up', x, y, down]); down = null; }
        else events.push(['wheel', x, y, Math.round((r() - 0.5) * 600)]);
    }
    if (down !== null) events.push(['up', x, y, down]);
    return { do: 'burst', events };
}

const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));

async function perform(page, a) {
    const { width: w, height: h } = VIEWPORT;
    const inside = ([x, y]) => [clamp(x, 0, w - 1), clamp(y, 0, h - 1)];
    switch (a.do) {
        case 'click': {
            const [x, y] = inside(a.at);
            await page.mouse.click(x, y, { button: a.button, clickCount: a.clicks });
            break;
        }
        case 'drag': {
            const [x0, y0] = inside(a.from);
            const [x1, y1] = inside(a.to);
            await page.mouse.move(x0, y0);
            await page.mouse.down({ button: a.button });
            await page.mouse.move(x1, y1, { steps: a.steps });
            await page.mouse.up({ button: a.button });
            break;
        }
        case 'wheel': {
            const [x, y] = inside(a.at);
            await page.mouse.move(x, y);
            await page.mouse.wheel(a.dx, a.dy);
            break;
        }
        case 'key':
            await page.keyboard.press(a.key);
            break;
        case 'type':
            await page.keyboard.type(a.text);
            break;
        case 'burst':
            // Dispatched on the canvas, where eframe listens; untrusted events, but eframe reads only their fields.
            await page.evaluate((events) => {
                const canvas = document.getElementById('the_canvas_id');
                if (!canvas) return;
                const base = { bubbles: true, cancelable: true, composed: true };
                for (const [kind, x, y, extra] of events) {
                    if (kind === 'key') {
                        for (const type of ['keydown', 'keyup']) canvas.dispatchEvent(new KeyboardEvent(type, { ...base, key: x }));
                        continue;
                    }
                    const at = { ...base, clientX: x, clientY: y, pointerId: 1, pointerType: 'mouse', isPrimary: true };
                    if (kind === 'move') canvas.dispatchEvent(new MouseEvent('mousemove', at));
                    else if (kind === 'down') canvas.dispatchEvent(new PointerEvent('pointerdown', { ...at, button: extra, buttons: extra === 0 ? 1 : 2 }));
                    else if (kind === 'up') canvas.dispatchEvent(new PointerEvent('pointerup', { ...at, button: extra, buttons: 0 }));
                    else canvas.dispatchEvent(new WheelEvent('wheel', { ...at, deltaY: extra, deltaMode: 0 }));
                }
            }, a.events);
            break;
        default:
            throw new Error(`unknown action ${a.do}`);
    }
}

/** Fail now if the page shows a crash or logged an error. */
async function checkHealthy(page, errors, when) {
    const crash = await crashText(page);
    check(crash === null, `the page shows a crash ${when}:\n${crash}`);
    check(errors.page.length === 0, `page error ${when}:\n  ${errors.page.join('\n  ')}`);
    check(errors.console.length === 0, `console error ${when}:\n  ${errors.console.join('\n  ')}`);
}

// Where the top bar's run controls are at the test's 1280×800 viewport (egui draws no DOM to query; the top bar's
// layout does not depend on the scenario or the side panel). A click is verified through the status afterwards.
const PLAY_BUTTON = [36, 37];
const RESET_BUTTON = [157, 37];
const SCENARIO_MENU = [34, 12];
const PAPER_PRESET_ITEM = [34, 59];

/**
 * Bring the app back to playing live: Escape (leave menus, popups and text fields), then Space if it is merely
 * paused, the Play button if it is looking back in history (Space does not leave look-back) or Space did not help,
 * Reset if the run keeps stopping on an error, and Scenario → paper if it still does (Reset keeps the live gain
 * edits, and the monkey may have typed gains such as 1e9 that make any run diverge: the app then says so, correctly).
 */
async function bringBackToPlaying(page, log) {
    for (let i = 0; i < 3; i++) await page.keyboard.press('Escape');
    // Park the pointer on the 3D view so that no tooltip covers a button.
    await page.mouse.move(VIEWPORT.width - 200, 200);
    await sleep(300);
    let status = await readStatus(page);
    for (let attempt = 0; attempt < 8; attempt++) {
        if (status.playing && status.scrubbed_time_secs == null) break;
        let what;
        if (attempt === 3 && status.last_error) {
            what = 'Reset button';
            await page.mouse.click(...RESET_BUTTON);
        } else if (attempt === 5 && status.last_error) {
            what = 'Scenario menu → paper (discards the live edits)';
            await page.mouse.click(...SCENARIO_MENU);
            await sleep(1500);
            await page.mouse.click(...PAPER_PRESET_ITEM);
        } else if (status.scrubbed_time_secs == null && attempt === 0) {
            what = 'Space';
            await page.keyboard.press('Space');
        } else {
            what = 'Play button';
            await page.mouse.click(...PLAY_BUTTON);
        }
        await page.mouse.move(VIEWPORT.width - 200, 200);
        await sleep(700);
        const before = status;
        status = await readStatus(page);
        log.push({
            pressed: what,
            before: { playing: before.playing, scrubbed_time_secs: before.scrubbed_time_secs, last_error: before.last_error },
            after: { playing: status.playing, scrubbed_time_secs: status.scrubbed_time_secs, last_error: status.last_error },
        });
    }
    return status;
}

async function run(args) {
    const outDir = resolve(args.out);
    mkdirSync(outDir, { recursive: true });
    const shotPath = join(outDir, `monkey-${args.mode}.png`);
    const result = { mode: args.mode, seed: args.seed, monkey_secs: args.secs, ok: false, screenshot: shotPath };
    const browser = await launch(args.mode);
    let errors = { console: [], page: [], warnings: [] };
    const recent = [];
    const counts = {};
    const events = [];
    try {
        result.browser_version = browser.version();
        const rec = await newRecordedPage(browser);
        const page = rec.page;
        errors = rec.errors;
        // What a click can open: dismiss dialogs, close popups, let file choosers and downloads go by.
        page.on('dialog', (d) => { events.push(`dialog ${d.type()}: ${d.message()}`); d.dismiss().catch(() => {}); });
        page.on('popup', (p) => { events.push(`popup ${p.url()}`); p.close().catch(() => {}); });
        page.on('filechooser', () => events.push('file chooser (left empty)'));
        page.on('download', (d) => events.push(`download ${d.suggestedFilename()}`));

        const response = await page.goto(args.url, { waitUntil: 'load', timeout: 180_000 });
        check(response && response.ok(), `GET ${args.url} gave ${response ? response.status() : 'no response'}`);
        await waitForStatus(page, (s) => s.frames > 0 && s.sim_time_secs > 0, 'the app to run', 120_000, errors);

        // The monkey.
        const r = prng(args.seed);
        const start = Date.now();
        let n = 0;
        while (Date.now() - start < args.secs * 1000) {
            const a = randomAction(r);
            recent.push({ n, t_ms: Date.now() - start, ...a });
            if (recent.length > 300) recent.shift();
            await perform(page, a);
            counts[a.do] = (counts[a.do] ?? 0) + 1;
            if (a.events) counts.burst_events = (counts.burst_events ?? 0) + a.events.length;
            n++;
            await sleep(Math.floor(r() * 40));
            if (n % 25 === 0) await checkHealthy(page, errors, `after ${n} actions (seed ${args.seed})`);
        }
        result.actions = n;
        result.action_counts = counts;
        result.wall_secs = (Date.now() - start) / 1000;
        // Release anything the monkey may still hold.
        for (const button of ['left', 'right', 'middle']) await page.mouse.up({ button }).catch(() => {});
        await checkHealthy(page, errors, `after the monkey (${n} actions, seed ${args.seed})`);
        result.status_after_monkey = await readStatus(page);

        // Back to playing; then it is alive (frames advance) and the clock moves.
        const log = [];
        let status = await bringBackToPlaying(page, log);
        result.recovery = log;
        check(status.playing && status.scrubbed_time_secs == null,
            `could not bring the app back to playing after the monkey: ${JSON.stringify(log)}`);
        const { frames: frames0, sim_time_secs: t0 } = status;
        status = await waitForStatus(page, (s) => s.frames > frames0 + 2 && s.sim_time_secs > t0,
            'frames and sim time to advance after the monkey', 30_000, errors);
        result.sim_time_after = status.sim_time_secs;
        result.status_final = status;

        const png = await page.screenshot({ path: shotPath });
        const image = await analysePng(browser, png);
        result.image = image;
        check(!looksBlank(image), `the screenshot after the monkey looks blank (${shotPath})`);
        await checkHealthy(page, errors, 'at the end');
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
        result.events = events;
        result.last_actions = recent;
        result.console_warnings = errors.warnings;
        await browser.close();
    }
    writeFileSync(join(outDir, `monkey-${args.mode}.json`), JSON.stringify(result, null, 2) + '\n');
    return result;
}

const args = parseArgs(process.argv.slice(2));
console.log(`monkey ${args.mode}: seed ${args.seed} (replay with --seed ${args.seed}), ${args.secs} s`);
const r = await run(args);
if (r.ok) {
    const c = Object.entries(r.action_counts).map(([k, v]) => `${v} ${k}`).join(', ');
    console.log(`monkey ${r.mode}: PASS: ${r.actions} actions in ${fmt(r.wall_secs)} s (${c}), seed ${r.seed}`);
    console.log(`  afterwards: scenario ${r.status_final.scenario}, sim t = ${fmt(r.sim_time_after, 2)} s and advancing, ` +
        `${r.events.length} page event(s) (dialogs, popups, downloads), screenshot ${r.screenshot}`);
    process.exit(0);
} else {
    console.error(`monkey ${r.mode}: FAIL (seed ${r.seed}; replay with --seed ${r.seed}): ${r.error}`);
    console.error(`  last actions and details: ${join(resolve(args.out), `monkey-${r.mode}.json`)}`);
    process.exit(1);
}
