//! The app's Export menu: the figures it saves are the CLI's files byte for byte, the window CSV
//! holds exactly the rows inside the plots' window under trajectory.csv's header, and the 3D-view
//! picture (rendered offscreen on a real wgpu device: lavapipe or llvmpipe, no window) is a PNG of
//! twice the view's pixel size. Saved files are kept in memory instead of opening dialogs.

use containment::app::ContainmentApp;
use containment::app::exports::Export;
use containment::app::plots::TimeWindow;
use containment::sim::presets;
use egui_wgpu::wgpu;

/// demo-2d with a 2 s horizon, as `containment run demo-2d --t-end 2` runs it.
fn demo_2d_to(secs: f64) -> containment::sim::Scenario {
    let mut s = presets::get("demo-2d").expect("preset");
    s.integration.t_end_secs = secs;
    s
}

/// The app running `s`, paused, with saved files kept in memory.
fn app_of(s: containment::sim::Scenario) -> ContainmentApp {
    let mut app = ContainmentApp::from_scenario(s).expect("valid scenario");
    app.set_playing(false);
    app.keep_files_in_memory();
    app
}

#[test]
fn exported_figures_are_the_cli_files_byte_for_byte() {
    // The four SVGs the app saves for a run (and the core's render_run of the browser's path) equal
    // what `containment run demo-2d --t-end 2 --out DIR` writes, byte for byte.
    let dir = std::env::temp_dir().join(format!("containment-exports-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_containment"))
        .args(["run", "demo-2d", "--t-end", "2", "--out"])
        .arg(&dir)
        .output()
        .expect("the CLI runs");
    assert!(
        out.status.success(),
        "containment run failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );

    let mut app = app_of(demo_2d_to(2.0));
    app.run_mut()
        .run_to(2.0, |_| {})
        .expect("the run completes");
    let ctx = egui::Context::default();
    app.export(&ctx, Export::Figures);
    let saved = app.take_saved_files();
    let (core_run, diverged) =
        containment::digest::run_like_cli(&presets::get("demo-2d").expect("preset"), Some(2.0))
            .expect("valid");
    assert!(diverged.is_none());
    let core = containment::figures::render_run(&core_run);
    assert_eq!(saved.len(), 4, "four figures: {saved:?}");
    for (k, stem) in containment::figures::FIGURE_STEMS.iter().enumerate() {
        let cli = std::fs::read(dir.join(format!("{stem}.svg"))).expect("the CLI wrote the SVG");
        let (name, bytes) = &saved[k];
        assert_eq!(name, &format!("demo-2d-{stem}.svg"));
        assert!(
            bytes == &cli,
            "{stem}: the app's SVG differs from the CLI's"
        );
        let core_svg = core[k].1.as_ref().expect("drawn");
        assert!(
            core_svg.as_bytes() == cli,
            "{stem}: render_run differs from the CLI's"
        );
    }
    // One figure alone is the same bytes again.
    app.export(&ctx, Export::Figure(2));
    let one = app.take_saved_files();
    assert_eq!(one.len(), 1);
    assert_eq!(one[0].1, saved[2].1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_window_csv_has_exactly_the_rows_inside_the_plots_window() {
    // With the plots on "last 10 s" after 25 s, the window CSV is trajectory.csv's header plus
    // exactly the rows whose t is in the window, unchanged; the whole-history CSV is all of them.
    let mut app = app_of(demo_2d_to(25.0));
    app.run_mut()
        .run_to(25.0, |_| {})
        .expect("the run completes");
    app.settings_mut().plots.window = TimeWindow::Last10;
    let (t_lo, t_hi) = app.visible_window().expect("samples");
    assert!(
        (t_hi - t_lo - 10.0).abs() < 1e-9 && t_hi > 24.9,
        "{t_lo}..{t_hi}"
    );

    let ctx = egui::Context::default();
    app.export(&ctx, Export::CsvWindow);
    app.export(&ctx, Export::CsvAll);
    let saved = app.take_saved_files();
    assert_eq!(saved.len(), 2);
    let window = String::from_utf8(saved[0].1.clone()).expect("UTF-8");
    let all = String::from_utf8(saved[1].1.clone()).expect("UTF-8");
    assert_eq!(all, containment::export::csv_string(app.run()));

    let mut all_lines = all.lines();
    let header = all_lines.next().expect("header");
    let mut win_lines = window.lines();
    assert_eq!(
        win_lines.next(),
        Some(header),
        "same header as trajectory.csv"
    );
    let inside: Vec<&str> = all_lines
        .filter(|row| {
            let t: f64 = row
                .split(',')
                .next()
                .and_then(|c| c.parse().ok())
                .expect("t");
            t >= t_lo && t <= t_hi
        })
        .collect();
    let got: Vec<&str> = win_lines.collect();
    assert!(!got.is_empty());
    assert_eq!(got, inside);
    let times: Vec<f64> = app
        .run()
        .recorder()
        .samples()
        .iter()
        .map(|s| s.t_secs)
        .filter(|t| *t >= t_lo && *t <= t_hi)
        .collect();
    assert_eq!(got.len(), times.len());
    assert!(saved[0].0.starts_with("demo-2d-trajectory-") && saved[0].0.ends_with("s.csv"));
}

/// A wgpu device without a window (Vulkan on lavapipe, or GL on llvmpipe).
fn headless_device() -> (wgpu::Device, wgpu::Queue, String) {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN | wgpu::Backends::GL,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
        .expect("no wgpu adapter: install mesa-vulkan-drivers (lavapipe) as scripts/install-system-deps.sh does");
    let info = adapter.get_info();
    let (device, queue) =
        pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default()))
            .expect("a wgpu device");
    (device, queue, format!("{:?} {}", info.backend, info.name))
}

#[test]
fn the_3d_view_picture_is_a_png_of_twice_the_view_size() {
    // Through the app's own frame path (ui_root with a GPU, paint callbacks prepared by an egui-wgpu
    // renderer), "Picture (PNG, 2×)" saves a PNG that decodes to exactly 2 × the view's pixel size
    // and shows a scene (many colours), not an empty clear.
    let (device, queue, adapter) = headless_device();
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let mut renderer = egui_wgpu::Renderer::new(
        &device,
        format,
        egui_wgpu::RendererOptions {
            msaa_samples: 1,
            depth_stencil_format: Some(containment::app::view3d::DEPTH_FORMAT),
            dithering: false,
            ..Default::default()
        },
    );
    containment::app::view3d::install_into(&mut renderer, &device, format, 1);

    let mut app = ContainmentApp::new_headless();
    app.keep_files_in_memory();
    let ctx = egui::Context::default();
    let (w, h) = (1200.0, 800.0);
    let mut saved = Vec::new();
    for frame in 0..40 {
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(w, h),
            )),
            ..Default::default()
        };
        let mut out = ctx.run_ui(input, |ui| app.ui_root(ui, true));
        if frame == 5 {
            app.export(&ctx, Export::Picture);
        }
        for (id, deltas) in out.textures_delta.set.drain() {
            for delta in deltas {
                renderer.update_texture(&device, &queue, id, &delta);
            }
        }
        for id in out.textures_delta.free.drain() {
            renderer.free_texture(&id);
        }
        let prims = ctx.tessellate(out.shapes, out.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [w as u32, h as u32],
            pixels_per_point: out.pixels_per_point,
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        let cmds = renderer.update_buffers(&device, &queue, &mut encoder, &prims, &screen);
        queue.submit(cmds.into_iter().chain([encoder.finish()]));
        saved.extend(app.take_saved_files());
        if !saved.is_empty() {
            break;
        }
    }
    assert!(
        app.error_text().is_none(),
        "error on {adapter}: {:?}",
        app.error_text()
    );
    assert_eq!(saved.len(), 1, "one PNG saved on {adapter}");
    let [vw, vh] = app.settings().view3d.size_px().expect("the view was drawn");
    let (name, bytes) = &saved[0];
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).expect("decodes");
    assert_eq!(
        (info.width, info.height),
        (2 * vw, 2 * vh),
        "{name} on {adapter}"
    );
    assert_eq!(info.color_type, png::ColorType::Rgba);
    let colours: std::collections::HashSet<&[u8]> = pixels.chunks_exact(4).collect();
    assert!(
        colours.len() > 50,
        "{name}: only {} colours on {adapter}",
        colours.len()
    );
    assert_eq!(name, &format!("paper-3d-view-{}x{}.png", 2 * vw, 2 * vh));
    std::fs::write(std::env::temp_dir().join(name), bytes).ok();
}

#[test]
fn the_export_menu_saves_through_the_files_layer_and_needs_a_gpu_for_pictures() {
    // Export ▸ "Trajectory CSV of the whole history…" clicked in the UI saves trajectory.csv's
    // bytes; without a GPU renderer the picture and video entries are disabled, and asking for a
    // picture anyway says why instead of waiting forever.
    let mut app = app_of(demo_2d_to(3.0));
    app.run_mut().run_to(1.0, |_| {}).expect("runs");
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1400.0, 1000.0))
        .build_ui_state(|ui, app: &mut ContainmentApp| app.ui_root(ui, false), app);
    h.run_steps(2);
    h.get_by_label("Export").click();
    h.run_steps(2);
    use egui_kittest::kittest::{NodeT as _, Queryable as _};
    let picture = h.get_by_label("Picture (PNG, 2× resolution)…");
    assert!(picture.accesskit_node().is_disabled());
    h.get_by_label("Trajectory CSV of the whole history…")
        .click();
    h.run_steps(2);
    let saved = h.state_mut().take_saved_files();
    assert_eq!(saved.len(), 1);
    assert_eq!(saved[0].0, "demo-2d-trajectory.csv");
    assert_eq!(
        saved[0].1,
        containment::export::csv_string(h.state().run()).into_bytes()
    );
    let ctx = egui::Context::default();
    h.state_mut().export(&ctx, Export::Picture);
    assert!(
        h.state()
            .error_text()
            .is_some_and(|e| e.contains("no GPU renderer"))
    );
}
