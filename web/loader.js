// Loads the wasm-bindgen output (containment.js + containment_bg.wasm, made by scripts/build-web.sh).
// Instantiating the module runs the binary's main(), which starts eframe; a failure to even load
// (no WebAssembly, a missing file) is shown in the page the same way as a crash inside the app.
// Once loaded, the module's test hooks (src/app/web.rs) are on window.__containment_api for web/e2e.mjs:
// run_digest(name, secs?), run_digest_steps(name, steps), bench(model, followers, steps),
// figures(name, secs?) (Figs. 2-5 as SVG text) and export(what) (an Export-menu entry on the next frame).
// window.__containment_video is the WebM recorder the app's Export menu drives (src/app/web.rs).
import init, * as wasm from './containment.js';

// WebM of a region of the app's canvas. A WebGL/WebGPU canvas cannot be copied with drawImage outside the task
// that drew it (its buffer is gone by then), so the canvas's own captureStream() plays into a hidden <video>, every
// animation frame copies the region from that video into a 2D canvas, and the 2D canvas's captureStream() feeds a
// MediaRecorder, started with the first copied frame. start(x, y, w, h) takes canvas pixels; stop() resolves to the
// Blob.
window.__containment_video = (() => {
    let active = null;
    return Object.freeze({
        start(x, y, w, h) {
            if (active) throw new Error('a recording is already running');
            if (typeof MediaRecorder !== 'function') throw new Error('this browser has no MediaRecorder');
            const type = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm']
                .find((t) => MediaRecorder.isTypeSupported(t));
            if (!type) throw new Error('this browser cannot record WebM');
            const source = document.getElementById('the_canvas_id');
            const live = source.captureStream(30);
            const video = document.createElement('video');
            video.muted = true;
            video.srcObject = live;
            video.play().catch(() => {});
            const crop = document.createElement('canvas');
            // Even sizes: VP8/VP9 encoders want them.
            crop.width = Math.max(2, 2 * Math.floor(w / 2));
            crop.height = Math.max(2, 2 * Math.floor(h / 2));
            const ctx2d = crop.getContext('2d');
            const chunks = [];
            const recorder = new MediaRecorder(crop.captureStream(30), { mimeType: type });
            recorder.ondataavailable = (e) => { if (e.data.size > 0) chunks.push(e.data); };
            let frame = 0;
            const copy = () => {
                if (video.readyState >= 2) {
                    ctx2d.drawImage(video, x, y, crop.width, crop.height, 0, 0, crop.width, crop.height);
                    if (recorder.state === 'inactive') recorder.start(250);
                }
                frame = requestAnimationFrame(copy);
            };
            copy();
            const stopSource = () => {
                cancelAnimationFrame(frame);
                live.getTracks().forEach((t) => t.stop());
                video.srcObject = null;
            };
            active = { recorder, chunks, stopSource };
        },
        stop() {
            const a = active;
            active = null;
            if (!a) return Promise.reject(new Error('no recording is running'));
            if (a.recorder.state === 'inactive') {
                a.stopSource();
                return Promise.reject(new Error('no frame of the canvas arrived before Stop'));
            }
            return new Promise((resolve, reject) => {
                a.recorder.onstop = () => { a.stopSource(); resolve(new Blob(a.chunks, { type: 'video/webm' })); };
                a.recorder.onerror = (e) => { a.stopSource(); reject(e.error ?? new Error('MediaRecorder failed')); };
                a.recorder.stop();
            });
        },
    });
})();

function showLoadFailure(error, what = 'The app has crashed: it could not be loaded.') {
    console.error('containment: could not load the app:', error);
    const area = document.getElementById('loading_text') ?? document.body.appendChild(document.createElement('div'));
    area.id = 'loading_text';
    area.className = 'crashed';
    area.replaceChildren();
    const heading = document.createElement('p');
    heading.textContent = `${what} The message below is also in the developer console.`;
    const detail = document.createElement('pre');
    detail.textContent = String(error && error.stack ? error.stack : error);
    area.append(heading, detail);
    const canvas = document.getElementById('the_canvas_id');
    if (canvas) canvas.style.display = 'none';
}

// scripts/build-web.sh sets this to true when it builds with SIMD128 (its default).
const NEEDS_SIMD = false;
// The smallest module with a SIMD128 instruction (i8x16.splat, i8x16.popcnt), as wasm-feature-detect tests it.
const SIMD_PROBE = new Uint8Array([0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 10, 1, 8, 0,
    65, 0, 253, 15, 253, 98, 11]);

if (typeof WebAssembly !== 'object') {
    showLoadFailure('this browser has no WebAssembly');
} else if (NEEDS_SIMD && !WebAssembly.validate(SIMD_PROBE)) {
    showLoadFailure('this build uses WebAssembly SIMD (fixed-width 128-bit), which this browser lacks; ' +
        'SIMD is in Chrome and Edge 91+, Firefox 89+ and Safari 16.4+. Update the browser, or build the ' +
        'app for older browsers with WASM_SIMD=0 bash scripts/build-web.sh --release.',
    'This browser cannot run this build of the app.');
} else {
    init()
        .then(() => {
            window.__containment_api = Object.freeze({
                run_digest: wasm.containment_run_digest,
                run_digest_steps: wasm.containment_run_digest_steps,
                bench: wasm.containment_bench,
                figures: wasm.containment_figures,
                export: wasm.containment_export,
            });
        })
        .catch(showLoadFailure);
}
