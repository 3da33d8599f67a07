// Helpers shared by the browser tests and tools (web/*.mjs): command-line options, Chromium flag sets, launching a page that
// records console and page errors, reading the app's status object, the crash text, and judging screenshots.

import { parseArgs } from 'node:util';
import { chromium } from 'playwright-core';

export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';

// Flags measured to work on SwiftShader (see shared docs/toolchain.md). Playwright adds --headless, a fresh
// user-data-dir and --no-first-run / --disable-background-networking / --disable-component-update / --disable-sync.
export const COMMON_FLAGS = ['--no-sandbox', '--disable-quic'];
export const MODE_FLAGS = {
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

export const VIEWPORT = { width: 1280, height: 800 };

// Command-line options through node's util.parseArgs (strict: an unknown option or a missing value
// calls `usage` with the parser's message). `spec` maps each long option to its default and
// whether it is a number; the result has camelCase keys (`--bench-steps` → `benchSteps`), numbers
// as `Number(text)` (NaN if not one: the caller's checks name it), and `help` for -h/--help.
export function options(argv, spec, usage) {
    const parserOptions = { help: { type: 'boolean', short: 'h' } };
    for (const name of Object.keys(spec)) parserOptions[name] = { type: 'string' };
    let values;
    try {
        ({ values } = parseArgs({ args: argv, options: parserOptions, strict: true, allowPositionals: false }));
    } catch (e) {
        usage(e.message);
    }
    const out = { help: values.help === true };
    for (const [name, { default: dflt = null, number = false }] of Object.entries(spec)) {
        const key = name.replace(/-([a-z])/g, (_, c) => c.toUpperCase());
        const text = values[name];
        out[key] = text === undefined ? dflt : number ? Number(text) : text;
    }
    return out;
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/** A failed check: its message is what the user reads. */
export class CheckFailed extends Error {}

export function check(condition, message) {
    if (!condition) throw new CheckFailed(message);
}

/** Launch Chromium with the flag set of `mode`. */
export async function launch(mode) {
    return chromium.launch({
        executablePath: CHROMIUM,
        headless: true,
        args: [...COMMON_FLAGS, ...MODE_FLAGS[mode]],
        timeout: 60_000,
    });
}

/** A page of the fixed viewport whose console errors, warnings and page errors are collected into `errors`. */
export async function newRecordedPage(browser) {
    const errors = { console: [], page: [], warnings: [] };
    const page = await browser.newPage({ viewport: VIEWPORT });
    page.on('console', (msg) => {
        const text = `${msg.text()} (${msg.location().url || 'page'})`;
        if (msg.type() === 'error') errors.console.push(text);
        else if (msg.type() === 'warning') errors.warnings.push(text);
    });
    page.on('pageerror', (err) => errors.page.push(err.stack ?? String(err)));
    page.on('crash', () => errors.page.push('the renderer process crashed'));
    return { page, errors };
}

export async function readStatus(page) {
    return page.evaluate(() => window.__containment ?? null);
}

/** The crash/loading area's text if the app shows a crash, else null. */
export async function crashText(page) {
    return page.evaluate(() => {
        const el = document.getElementById('loading_text');
        return el && el.classList.contains('crashed') ? el.innerText : null;
    });
}

/** Wait until `pred(status)` holds, failing early on a crash message, a page error or the deadline. */
export async function waitForStatus(page, pred, what, timeoutMs, errors) {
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

/**
 * page.screenshot, tried once more a second later when Chromium answers "Unable to capture screenshot" (seen once in
 * a headless WebGPU run, on a page that had drawn and whose text check had passed; the second try is a fresh capture,
 * so a page that cannot be captured still fails).
 */
export async function screenshot(page, opts) {
    try {
        return await page.screenshot(opts);
    } catch (e) {
        if (!String(e?.message ?? e).includes('Unable to capture screenshot')) throw e;
        console.error(`screenshot: ${String(e.message).split('\n')[0]}; trying once more`);
        await sleep(1000);
        return await page.screenshot(opts);
    }
}

/** Count colours in a PNG by decoding it in a blank page (no PNG library needed). */
export async function analysePng(browser, pngBuffer) {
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

/** Whether an analysed screenshot looks blank (one colour almost everywhere, or hardly any colours). */
export function looksBlank(image) {
    return !(image.distinct_colours >= 32 && image.most_common_colour_fraction < 0.98);
}

export const fmt = (x, digits = 1) => (typeof x === 'number' ? x.toFixed(digits) : String(x));
