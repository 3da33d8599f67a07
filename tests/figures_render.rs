//! The figures' geometry and rasters: sub-pixel coordinates, smooth paths at 4×, PDF and PNG
//! that match the SVG's size, log axes at decades, a one-column layout, `containment figures DIR`
//! giving the same bytes as `containment run`, and the reusable time-series figure.

use containment::cli::figures::{self, FigureOptions};
use containment::sim::{Run, presets};

#[path = "support/figures.rs"]
mod support;
use support::*;

/// The SVG text of the four figures of `run` at `opts.size`.
fn render(run: &Run, size: &figures::FigureSize) -> Vec<String> {
    figures::render_all(&figures::FigureData::from_run(run), size)
        .into_iter()
        .map(|(stem, svg)| svg.unwrap_or_else(|e| panic!("{stem}: {e:#}")))
        .collect()
}

/// Display (CSS) pixels per SVG user unit: the root's width in pt over its viewBox width.
fn px_per_unit(doc: &roxmltree::Document) -> f64 {
    let root = doc.root_element();
    let width = root.attribute("width").expect("width");
    let pt: f64 = width
        .strip_suffix("pt")
        .expect("width in pt")
        .parse()
        .expect("a number");
    let vb_w: f64 = root
        .attribute("viewBox")
        .expect("viewBox")
        .split_whitespace()
        .nth(2)
        .expect("viewBox width")
        .parse()
        .expect("a number");
    pt * 96.0 / 72.0 / vb_w
}

/// Every `(x, y)` of the `<polyline>`s stroked in `stroke`, in display pixels.
fn polyline_points_px(svg: &str, stroke: &str) -> Vec<Vec<(f64, f64)>> {
    let doc = roxmltree::Document::parse(svg).expect("the SVG parses as XML");
    let k = px_per_unit(&doc);
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(stroke))
        .map(|n| {
            n.attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').expect("x,y");
                    (
                        x.parse::<f64>().expect("x") * k,
                        y.parse::<f64>().expect("y") * k,
                    )
                })
                .collect()
        })
        .collect()
}

#[test]
fn path_coordinates_are_not_whole_display_pixels() {
    // Property: mapped through the root's width and viewBox to display pixels, most vertices of
    // every follower's path in Fig. 2 fall between whole pixels (plotters alone rounds every one
    // to a whole pixel, which zooms into a staircase), and the root declares a physical size.
    let s = presets::get("paper").expect("paper preset");
    let run = run(&s, 3.0);
    let svgs = render(&run, &figures::FigureSize::default());
    let doc = roxmltree::Document::parse(&svgs[0]).expect("fig2 parses");
    assert_eq!(doc.root_element().attribute("width"), Some("600pt"));
    assert_eq!(doc.root_element().attribute("height"), Some("450pt"));
    for i in 0..run.sim().num_followers() {
        let lines = polyline_points_px(&svgs[0], &hex(i));
        let path = lines
            .iter()
            .max_by_key(|l| l.len())
            .expect("a path for the follower");
        assert!(path.len() > 10, "follower {i}: {} points", path.len());
        let fractional = path
            .iter()
            .flat_map(|&(x, y)| [x, y])
            .filter(|v| (v - v.round()).abs() > 1e-6)
            .count();
        let share = fractional as f64 / (2 * path.len()) as f64;
        assert!(
            share > 0.8,
            "follower {i}: only {:.0} % of coordinates are sub-pixel",
            share * 100.0
        );
    }
}

/// RGBA pixels of a PNG and its size.
fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>, Option<png::PixelDimensions>) {
    let decoder = png::Decoder::new(bytes);
    let mut reader = decoder.read_info().expect("a valid PNG");
    let dims = reader.info().pixel_dims;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG pixels");
    assert_eq!(info.color_type, png::ColorType::Rgba);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf, dims)
}

/// Share of "kinks" along a line of colour `rgb` in an RGBA image: per column, the line's centre
/// (mid-point of the only run of pixels close to the colour, 2–16 px thick); over three
/// neighbouring columns that all have one, a kink is a second difference of the centre ≥ 1.5 px.
/// A smooth curve bends gradually; a one-pixel staircase zoomed 4× jumps by 4 px every few
/// columns. Returns (kinks / triples, triples).
fn kink_share(w: u32, h: u32, px: &[u8], rgb: [u8; 3]) -> (f64, usize) {
    let close = |x: u32, y: u32| {
        let k = ((y * w + x) * 4) as usize;
        px.get(k..k + 3).is_some_and(|p| {
            p.iter()
                .zip(rgb)
                .map(|(&a, b)| (f64::from(a) - f64::from(b)).powi(2))
                .sum::<f64>()
                .sqrt()
                < 60.0
        })
    };
    let centres: Vec<Option<f64>> = (0..w)
        .map(|x| {
            let mut runs = Vec::new();
            let mut y = 0;
            while y < h {
                if close(x, y) {
                    let start = y;
                    while y < h && close(x, y) {
                        y += 1;
                    }
                    runs.push((start, y));
                } else {
                    y += 1;
                }
            }
            match runs[..] {
                [(a, b)] if (2..=16).contains(&(b - a)) => Some(f64::from(a + b) / 2.0),
                _ => None,
            }
        })
        .collect();
    let (mut kinks, mut triples) = (0, 0);
    for c in centres.windows(3) {
        if let [Some(a), Some(b), Some(d)] = c {
            triples += 1;
            if (a - 2.0 * b + d).abs() >= 1.5 {
                kinks += 1;
            }
        }
    }
    (f64::from(kinks) / triples.max(1) as f64, triples)
}

#[test]
fn follower_paths_rendered_at_4x_are_smooth_not_staircases() {
    // Property: smoothness measure = share of "kinks" (see kink_share) along follower 1's path in
    // Fig. 2 rendered at 4× (384 DPI) through the PNG path; it stays under 5 %, while the same
    // figure with its path vertices rounded to whole display pixels (what plotters wrote before)
    // has at least three times as many, so the measure does tell a staircase from a curve.
    let s = presets::get("paper").expect("paper preset");
    let run = run(&s, 20.0);
    let svg = render(&run, &figures::FigureSize::default()).remove(0);
    let png = figures::svg_to_png(&svg, 384.0).expect("PNG");
    let (w, h, px, _) = decode_png(&png);
    assert_eq!((w, h), (3200, 2400));
    let rgb = figures::follower_rgb(0);
    let (smooth, n) = kink_share(w, h, &px, rgb);
    assert!(n > 300, "only {n} measurable columns");
    assert!(smooth < 0.05, "{:.1} % kinks at 4×", smooth * 100.0);

    // The negative control: follower 1's path as plotters drew it before, densely sampled and
    // every sample rounded to a whole display pixel (consecutive duplicates dropped).
    let doc = roxmltree::Document::parse(&svg).expect("fig2 parses");
    let k = px_per_unit(&doc);
    let mut rounded = svg.clone();
    for n in doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(&hex(0)))
    {
        let pts = n.attribute("points").unwrap_or("");
        let px: Vec<(f64, f64)> = pts
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').expect("x,y");
                (
                    x.parse::<f64>().expect("x") * k,
                    y.parse::<f64>().expect("y") * k,
                )
            })
            .collect();
        let mut snapped: Vec<(f64, f64)> = Vec::new();
        for w in px.windows(2) {
            let steps = ((w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) * 4.0)
                .ceil()
                .max(1.0);
            for j in 0..=steps as usize {
                let u = j as f64 / steps;
                let p = (
                    (w[0].0 + u * (w[1].0 - w[0].0)).round(),
                    (w[0].1 + u * (w[1].1 - w[0].1)).round(),
                );
                if snapped.last() != Some(&p) {
                    snapped.push(p);
                }
            }
        }
        let text: Vec<String> = snapped
            .iter()
            .map(|(x, y)| format!("{},{}", (x / k).round(), (y / k).round()))
            .collect();
        rounded = rounded.replace(pts, &text.join(" "));
    }
    let png = figures::svg_to_png(&rounded, 384.0).expect("PNG");
    let (w, h, px, _) = decode_png(&png);
    let (stairs, _) = kink_share(w, h, &px, rgb);
    eprintln!(
        "kinks at 4×: {:.2} % drawn, {:.2} % with whole-pixel vertices ({n} column triples)",
        smooth * 100.0,
        stairs * 100.0
    );
    assert!(
        stairs > 3.0 * smooth && stairs > 0.05,
        "staircase {:.1} % vs smooth {:.1} %: the measure does not discriminate",
        stairs * 100.0,
        smooth * 100.0
    );
}

/// The MediaBox of the PDF's only page, [x0, y0, x1, y1] in points.
fn pdf_media_box(bytes: &[u8]) -> [f64; 4] {
    let doc = lopdf::Document::load_mem(bytes).expect("a valid PDF");
    let pages = doc.get_pages();
    assert_eq!(pages.len(), 1, "one page");
    let id = *pages.values().next().expect("a page");
    let page = doc.get_dictionary(id).expect("the page dictionary");
    let media = page
        .get(b"MediaBox")
        .and_then(|o| o.as_array())
        .expect("a MediaBox");
    let mut out = [0.0; 4];
    for (o, v) in out.iter_mut().zip(media) {
        *o = match v {
            lopdf::Object::Integer(i) => *i as f64,
            lopdf::Object::Real(r) => f64::from(*r),
            other => panic!("MediaBox entry {other:?}"),
        };
    }
    out
}

#[test]
fn pdf_and_png_match_the_figure_size() {
    // Property: with --figures svg,pdf,png, --dpi 150 and --figure-size 4inx3in every figure is
    // written three times; the PDF parses back with one page whose MediaBox is 288 × 216 pt and
    // embeds its font, and the PNG decodes to 600 × 450 pixels with 150 DPI recorded.
    let s = presets::get("paper").expect("paper preset");
    let run = run(&s, 3.0);
    let dir = out_dir("formats");
    let opts = FigureOptions {
        formats: figures::parse_formats("svg,pdf,png").expect("formats"),
        dpi: 150.0,
        size: figures::parse_figure_size("4inx3in").expect("size"),
    };
    figures::write_run(&run, &dir, &opts).expect("figures are written");
    for stem in figures::FIGURE_STEMS {
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("svg");
        assert!(
            svg.starts_with("<svg width=\"288pt\" height=\"216pt\""),
            "{stem}"
        );
        let pdf = std::fs::read(dir.join(format!("{stem}.pdf"))).expect("pdf");
        let mb = pdf_media_box(&pdf);
        assert!(
            mb[0].abs() < 1e-3
                && mb[1].abs() < 1e-3
                && (mb[2] - 288.0).abs() < 0.05
                && (mb[3] - 216.0).abs() < 0.05,
            "{stem}.pdf MediaBox {mb:?}"
        );
        assert!(
            pdf.windows(9).any(|w| w == b"/FontFile"),
            "{stem}.pdf embeds no font file"
        );
        let png = std::fs::read(dir.join(format!("{stem}.png"))).expect("png");
        let (w, h, _, dims) = decode_png(&png);
        assert_eq!((w, h), (600, 450), "{stem}.png");
        let dims = dims.expect("a pHYs chunk");
        assert_eq!(dims.unit, png::Unit::Meter);
        assert!(
            (f64::from(dims.xppu) * 0.0254 - 150.0).abs() < 0.1,
            "{stem}.png: {} px/m",
            dims.xppu
        );
    }
    let _ = std::fs::remove_dir_all(&dir);

    // The default size is 800 × 600 px = 600 × 450 pt; Fig. 4 of the paper grows with its panels.
    let svgs = render(&run, &figures::FigureSize::default());
    let mb = pdf_media_box(&figures::svg_to_pdf(&svgs[0]).expect("pdf"));
    assert!((mb[2] - 600.0).abs() < 0.05 && (mb[3] - 450.0).abs() < 0.05);
    let (w, h, _, _) = decode_png(&figures::svg_to_png(&svgs[0], 96.0).expect("png"));
    assert_eq!((w, h), (800, 600));
    let (_, h4, _, _) = decode_png(&figures::svg_to_png(&svgs[2], 96.0).expect("png"));
    assert!(h4 > 800, "fig4 of a 6-coordinate run is {h4} px tall");
}

/// Every `<text>` content of an SVG.
fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("SVG parses");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_owned())
        .collect()
}

#[test]
fn log_axes_are_labelled_at_whole_decades_with_superscripts() {
    // Property: the log panel of Fig. 4 labels at least two ticks, every one of them 10 with a
    // superscript exponent (10⁻¹, 10⁰, …), consecutive, and never a fractional power or "10^".
    let s = presets::get("paper").expect("paper preset");
    let run = run(&s, 30.0);
    let svg = render(&run, &figures::FigureSize::default()).remove(2);
    let sup = |c: char| "⁰¹²³⁴⁵⁶⁷⁸⁹⁻".contains(c);
    let exps: Vec<i32> = texts(&svg)
        .iter()
        .filter_map(|t| t.strip_prefix("10"))
        .filter(|e| !e.is_empty() && e.chars().all(sup))
        .map(|e| {
            let digits: String = e
                .chars()
                .map(|c| match c {
                    '⁻' => '-',
                    c => {
                        char::from(b'0' + "⁰¹²³⁴⁵⁶⁷⁸⁹".chars().position(|d| d == c).unwrap() as u8)
                    }
                })
                .collect();
            digits.parse().expect("an exponent")
        })
        .collect();
    assert!(exps.len() >= 2, "decade labels: {exps:?}");
    let mut sorted = exps.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(
        sorted.len(),
        exps.len(),
        "a decade is labelled twice: {exps:?}"
    );
    assert!(
        sorted
            .windows(2)
            .all(|w| w[1] - w[0] == sorted[1] - sorted[0]),
        "uneven decades {sorted:?}"
    );
    assert!(
        sorted.first() < Some(&-2),
        "30 s of the paper reach below 10⁻²: {sorted:?}"
    );
    assert!(!svg.contains("10^"), "a ^ label");
}

#[test]
fn a_one_column_figure_keeps_its_fonts_and_moves_the_legend_on_top() {
    // Property: at --figure-size 3.5in the text keeps its point size (the same font-size in
    // display pixels as at the default width) and Fig. 2's legend sits above the plot, so the
    // plot keeps most of the width.
    let s = presets::get("paper").expect("paper preset");
    let run = run(&s, 3.0);
    let font_px = |svg: &str| -> Vec<f64> {
        let doc = roxmltree::Document::parse(svg).expect("SVG parses");
        let k = px_per_unit(&doc);
        let mut v: Vec<f64> = doc
            .descendants()
            .filter_map(|n| n.attribute("font-size"))
            .map(|f| (f.parse::<f64>().expect("size") * k * 100.0).round() / 100.0)
            .collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let wide = render(&run, &figures::FigureSize::default());
    let narrow = render(&run, &figures::parse_figure_size("3.5in").expect("size"));
    for (k, (a, b)) in wide.iter().zip(&narrow).enumerate() {
        assert_eq!(font_px(a), font_px(b), "figure {k}: font sizes differ");
    }
    // All four figures use the same few sizes (title, axis, ticks/legend, notes).
    let all: std::collections::BTreeSet<String> = wide
        .iter()
        .flat_map(|s| font_px(s))
        .map(|v| format!("{v}"))
        .collect();
    assert!(all.len() <= 4, "font sizes in use: {all:?}");
    let doc = roxmltree::Document::parse(&narrow[0]).expect("fig2 parses");
    let k = px_per_unit(&doc);
    let f1 = doc
        .descendants()
        .find(|n| n.has_tag_name("text") && n.text().map(str::trim) == Some("F1"))
        .expect("F1 in the legend");
    let y: f64 = f1.attribute("y").expect("y").parse().expect("y");
    assert!(
        y * k < 80.0,
        "the legend is at y = {} px, not on top",
        y * k
    );
}

#[test]
fn re_rendering_a_run_directory_gives_the_same_bytes() {
    // Property: `containment figures DIR` on the trajectory.csv and summary.json that
    // `containment run --out DIR` wrote produces byte-identical SVGs, for the paper (6-D AUVs),
    // the two-link arms (joint space) and a 1-D run.
    for (preset, t_end) in [("paper", "5"), ("arms", "1"), ("demo-2d", "2")] {
        let a = out_dir(&format!("rerender-run-{preset}"));
        let b = out_dir(&format!("rerender-dir-{preset}"));
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_containment"))
            .args(["run", preset, "--t-end", t_end, "--out"])
            .arg(&a)
            .output()
            .expect("run");
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        for f in ["trajectory.csv", "summary.json"] {
            std::fs::copy(a.join(f), b.join(f)).expect("copy");
        }
        let again = std::process::Command::new(env!("CARGO_BIN_EXE_containment"))
            .arg("figures")
            .arg(&b)
            .output()
            .expect("figures");
        assert!(
            again.status.success(),
            "{}",
            String::from_utf8_lossy(&again.stderr)
        );
        for f in FIGURES {
            let (x, y) = (
                std::fs::read(a.join(f)).expect("run's figure"),
                std::fs::read(b.join(f)).expect("figures' figure"),
            );
            assert!(x == y, "{preset}: {f} differs after re-rendering");
        }
        let _ = std::fs::remove_dir_all(&a);
        let _ = std::fs::remove_dir_all(&b);
    }

    // And in the library, for a 1-D scenario: read back equals drawn live.
    let s = one_dimensional_demo();
    let r = run(&s, 1.0);
    let dir = out_dir("rerender-dim1");
    let csv = std::fs::File::create(dir.join("trajectory.csv")).expect("csv");
    containment::export::write_csv(&r, csv).expect("csv written");
    let summary = containment::export::summary(&r, 0.0, None);
    std::fs::write(
        dir.join("summary.json"),
        serde_json::to_string(&summary).expect("json"),
    )
    .expect("summary written");
    let back = figures::FigureData::read_run_dir(&dir).expect("read back");
    let size = figures::FigureSize::default();
    let live: Vec<String> = render(&r, &size);
    let again: Vec<String> = figures::render_all(&back, &size)
        .into_iter()
        .map(|(_, s)| s.expect("svg"))
        .collect();
    assert!(live == again, "1-D figures differ after reading back");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_generic_time_series_figure_draws_each_series_in_its_colour() {
    // Property: time_series_figure (for comparison overlays) draws one polyline per series in its
    // colour, names them in the legend, labels a log axis at decades and scales like Figs. 2–5.
    let series: Vec<figures::Series> = (0..3)
        .map(|k| figures::Series {
            label: format!("variant {k}"),
            rgb: containment::palette::follower_rgb(k),
            width_px: 2.0,
            points: (0..500)
                .map(|j| {
                    let t = f64::from(j) * 0.1;
                    // Not a straight line on the log axis, which would simplify to two points.
                    (t, (-(0.1 + 0.05 * k as f64) * t).exp() * (1.5 + t.sin()))
                })
                .collect(),
        })
        .collect();
    let fig = figures::TimeSeriesFigure {
        title: "‖E₁‖ of three variants",
        caption: "",
        x_label: "t [s]",
        y_label: "‖E₁‖ [m]",
        y_axis: figures::YAxis::Log,
        series: &series,
    };
    let svg =
        figures::time_series_figure(&fig, &figures::parse_figure_size("120mm").expect("size"))
            .expect("svg");
    assert_svg("time series", &svg);
    assert_contains(
        "time series",
        &svg,
        &["variant 0", "variant 2", "t [s]", "10⁰", "10⁻¹"],
    );
    for k in 0..3 {
        assert!(data_lines(&svg, k) == 1, "series {k}");
    }
    assert!(figures::svg_to_pdf(&svg).is_ok() && figures::svg_to_png(&svg, 72.0).is_ok());
}

/// What `containment run` keeps of the samples as they go by (on the CSV thread) is what the
/// figures would copy out of the history after the run; past its budget it gives up, and the
/// figures come from the history instead.
#[test]
fn samples_kept_on_the_way_equal_the_history() {
    let s = presets::paper();
    let mut run = Run::new(&s, 64 << 20).expect("a valid scenario");
    let mut kept = figures::Collector::new(&run, usize::MAX);
    let mut small = figures::Collector::new(&run, 100_000);
    for sample in run.recorder().samples() {
        kept.push(sample);
        small.push(sample);
    }
    run.run_to_tapped(
        5.0,
        |_| {},
        |sample| {
            kept.push(sample);
            small.push(sample);
        },
    )
    .expect("the run completes");
    let kept = kept.into_samples().expect("within an unlimited budget");
    assert_eq!(kept.len(), run.recorder().samples().len());
    assert_eq!(
        figures::FigureData::of_run(&run, kept),
        figures::FigureData::from_run(&run)
    );
    assert!(
        small.into_samples().is_none(),
        "501 samples of 5 AUVs are more than 100 kB"
    );
}
