// Loads the wasm-bindgen output (containment.js + containment_bg.wasm, made by scripts/build-web.sh).
// Instantiating the module runs the binary's main(), which starts eframe; a failure to even load
// (no WebAssembly, a missing file) is shown in the page the same way as a crash inside the app.
// Once loaded, the module's test hooks (src/app/web.rs) are on window.__containment_api for web/e2e.mjs:
// run_digest(name, secs?), run_digest_steps(name, steps), bench(model, followers, steps),
// figures(name, secs?) (Figs. 2-5 as SVG text) and export(what) (an Export-menu entry on the next frame).
// window.__containment_video is the WebM recorder the app's Export menu drives (src/app/web.rs).
import init, * as wasm from './containment.js';

// WebM of a region of the app's canvas: every animation frame copies that region into a 2D canvas, whose
// captureStream() feeds a MediaRecorder. start(x, y, w, h) takes canvas pixels; stop() resolves to the Blob.
window.__containment_video = (() => {
    let active = null;
    return Object.freeze({
        start(x, y, w, h) {
            if (active) throw new Error('a recording is already running');
            if (typeof MediaRecorder !== 'function') throw new Error('this browser has no MediaRecorder');
            const source = document.getElementById('the_canvas_id');
            const crop = document.createElement('canvas');
            // Even sizes: VP8/VP9 encoders want them.
            crop.width = Math.max(2, 2 * Math.floor(w / 2));
            crop.height = Math.max(2, 2 * Math.floor(h / 2));
            const ctx2d = crop.getContext('2d');
            let frame = 0;
            const copy = () => {
                ctx2d.drawImage(source, x, y, crop.width, crop.height, 0, 0, crop.width, crop.height);
                frame = requestAnimationFrame(copy);
            };
            copy();
            const type = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm']
                .find((t) => MediaRecorder.isTypeSupported(t));
            if (!type) { cancelAnimationFrame(frame); throw new Error('this browser cannot record WebM'); }
            const recorder = new MediaRecorder(crop.captureStream(30), { mimeType: type });
            const chunks = [];
            recorder.ondataavailable = (e) => { if (e.data.size > 0) chunks.push(e.data); };
            recorder.start(250);
            active = { recorder, chunks, stopCopy: () => cancelAnimationFrame(frame), type };
        },
        stop() {
            const a = active;
            active = null;
            if (!a) return Promise.reject(new Error('no recording is running'));
            return new Promise((resolve, reject) => {
                a.recorder.onstop = () => { a.stopCopy(); resolve(new Blob(a.chunks, { type: 'video/webm' })); };
                a.recorder.onerror = (e) => { a.stopCopy(); reject(e.error ?? new Error('MediaRecorder failed')); };
                a.recorder.stop();
            });
        },
    });
})();

function showLoadFailure(error) {
    console.error('containment: could not load the app:', error);
    const area = document.getElementById('loading_text') ?? document.body.appendChild(document.createElement('div'));
    area.id = 'loading_text';
    area.className = 'crashed';
    area.replaceChildren();
    const heading = document.createElement('p');
    heading.textContent = 'The app has crashed: it could not be loaded. The message below is also in the developer console.';
    const detail = document.createElement('pre');
    detail.textContent = String(error && error.stack ? error.stack : error);
    area.append(heading, detail);
    const canvas = document.getElementById('the_canvas_id');
    if (canvas) canvas.style.display = 'none';
}

if (typeof WebAssembly !== 'object') {
    showLoadFailure('this browser has no WebAssembly');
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
