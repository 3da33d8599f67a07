// Loads the wasm-bindgen output (containment.js + containment_bg.wasm, made by scripts/build-web.sh).
// Instantiating the module runs the binary's main(), which starts eframe; a failure to even load
// (no WebAssembly, a missing file) is shown in the page the same way as a crash inside the app.
// Once loaded, the module's test hooks (src/app/web.rs) are on window.__containment_api for web/e2e.mjs:
// run_digest(name, secs?), run_digest_steps(name, steps), bench(model, followers, steps).
import init, * as wasm from './containment.js';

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
            });
        })
        .catch(showLoadFailure);
}
