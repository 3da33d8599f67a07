//! Figure options (formats, DPI, physical size) as the CLI parses them, and the conversion of a
//! figure's SVG into PDF (svg2pdf) and PNG (resvg): both parse the same SVG once with usvg
//! against one font database holding only the shipped font, so the three formats show the same
//! glyphs on every machine.

use crate::figures::FigureSize;
use anyhow::{Context as _, anyhow};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// The font every figure names first and the PDF/PNG are drawn with: Noto Sans Regular (SIL Open
/// Font License 1.1, assets/fonts/OFL.txt), subset to Latin, Greek and the maths symbols the
/// figures use (see assets/fonts/README.md).
const FONT_TTF: &[u8] = include_bytes!("../../../assets/fonts/NotoSans-Figures.ttf");
/// Family name inside [`FONT_TTF`].
pub const FONT_FAMILY: &str = "Noto Sans";

/// CSS pixels per inch: SVG user units, and the unit the figures are laid out in.
pub const PX_PER_INCH: f64 = 96.0;
/// Lowest accepted `--dpi`.
pub const MIN_DPI: f64 = 10.0;
/// Highest accepted `--dpi`.
pub const MAX_DPI: f64 = 2400.0;
/// Largest PNG written [pixels], so a high DPI on a large figure cannot exhaust memory (4 bytes each).
pub const MAX_PNG_PIXELS: f64 = 100e6;
/// Narrowest and widest accepted figure [in].
const WIDTH_IN: (f64, f64) = (1.5, 40.0);
/// Lowest and highest accepted figure [in].
const HEIGHT_IN: (f64, f64) = (1.0, 40.0);

/// Which files each figure is written as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Formats {
    /// `figN_….svg`.
    pub svg: bool,
    /// `figN_….pdf`, fonts embedded.
    pub pdf: bool,
    /// `figN_….png` at the chosen DPI.
    pub png: bool,
}

impl Default for Formats {
    fn default() -> Self {
        Self {
            svg: true,
            pdf: false,
            png: false,
        }
    }
}

/// Everything that shapes the written figure files.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FigureOptions {
    /// Output formats (default: SVG only).
    pub formats: Formats,
    /// Resolution of the PNGs [pixels per inch] (default: 300).
    pub dpi: f64,
    /// Physical size (default: 800 px wide).
    pub size: FigureSize,
}

impl Default for FigureOptions {
    fn default() -> Self {
        Self {
            formats: Formats::default(),
            dpi: 300.0,
            size: FigureSize::default(),
        }
    }
}

impl FigureOptions {
    /// Refuse a PNG so large it could exhaust memory, before any work is done. `height_px` is
    /// the figure's height where known, else ¾ of the width is assumed.
    pub fn check_png_budget(&self, height_px: Option<f64>) -> anyhow::Result<()> {
        if !self.formats.png {
            return Ok(());
        }
        let h = height_px
            .or(self.size.height_px)
            .unwrap_or(self.size.width_px * 0.75);
        let (w, h) = (
            (self.size.width_px / PX_PER_INCH * self.dpi).round(),
            (h / PX_PER_INCH * self.dpi).round(),
        );
        if w * h > MAX_PNG_PIXELS {
            return Err(anyhow!(
                "--dpi {} at this --figure-size gives a {w} × {h} PNG ({:.0} Mpx, over the {:.0} Mpx limit) (fix: lower --dpi, e.g. 300, or --figure-size)",
                self.dpi,
                w * h / 1e6,
                MAX_PNG_PIXELS / 1e6
            ));
        }
        Ok(())
    }
}

/// Parse `--figures`: a comma-separated list of svg, pdf, png.
pub fn parse_formats(s: &str) -> Result<Formats, String> {
    let mut f = Formats {
        svg: false,
        pdf: false,
        png: false,
    };
    for part in s.split(',').map(str::trim) {
        match part.to_ascii_lowercase().as_str() {
            "svg" => f.svg = true,
            "pdf" => f.pdf = true,
            "png" => f.png = true,
            "" => {}
            other => {
                return Err(format!(
                    "unknown figure format \"{other}\" (fix: a comma-separated list of svg, pdf and png, e.g. --figures svg,pdf,png)"
                ));
            }
        }
    }
    if !(f.svg || f.pdf || f.png) {
        return Err(
            "no figure format given (fix: a comma-separated list of svg, pdf and png, e.g. --figures svg,pdf)"
                .to_owned(),
        );
    }
    Ok(f)
}

/// Parse `--dpi`: a number from [`MIN_DPI`] to [`MAX_DPI`].
pub fn parse_dpi(s: &str) -> Result<f64, String> {
    let fix =
        format!("fix: a resolution from {MIN_DPI} to {MAX_DPI} pixels per inch, e.g. --dpi 300");
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("\"{s}\" is not a number ({fix})"))?;
    if !v.is_finite() || v <= 0.0 {
        return Err(format!("the DPI must be positive, not {s} ({fix})"));
    }
    if !(MIN_DPI..=MAX_DPI).contains(&v) {
        return Err(format!("{s} DPI is out of range ({fix})"));
    }
    Ok(v)
}

/// Parse `--figure-size`: `WIDTH` or `WIDTHxHEIGHT`, each a number with a unit (in, mm, cm, pt or
/// px); a height without a unit takes the width's, and vice versa (`3.5x2.5in`).
pub fn parse_figure_size(s: &str) -> Result<FigureSize, String> {
    let fix = "fix: WIDTH or WIDTHxHEIGHT with units in, mm, cm, pt or px, e.g. --figure-size 3.5in or --figure-size 180mmx120mm";
    let lower = s.trim().to_ascii_lowercase();
    let parts: Vec<&str> = lower.split(['x', '×']).map(str::trim).collect();
    let split = |p: &str| -> Result<(f64, Option<f64>), String> {
        let (num, unit) = p.split_at(p.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(p.len()));
        let v: f64 = num
            .trim()
            .parse()
            .map_err(|_| format!("\"{p}\" in \"{s}\" is not a length ({fix})"))?;
        let per_px = match unit.trim() {
            "" => None,
            "in" => Some(PX_PER_INCH),
            "mm" => Some(PX_PER_INCH / 25.4),
            "cm" => Some(PX_PER_INCH / 2.54),
            "pt" => Some(PX_PER_INCH / 72.0),
            "px" => Some(1.0),
            other => {
                return Err(format!("unknown unit \"{other}\" in \"{s}\" ({fix})"));
            }
        };
        Ok((v, per_px))
    };
    let (w, h) = match parts[..] {
        [w] => (split(w)?, None),
        [w, h] => (split(w)?, Some(split(h)?)),
        _ => return Err(format!("\"{s}\" is not a size ({fix})")),
    };
    let unit_w = w.1.or(h.and_then(|h| h.1));
    let Some(unit_w) = unit_w else {
        return Err(format!("\"{s}\" has no unit ({fix})"));
    };
    let width_px = w.0 * unit_w;
    let height_px = h.map(|(v, u)| v * u.unwrap_or(unit_w));
    let check = |what: &str, px: f64, (lo, hi): (f64, f64)| -> Result<(), String> {
        let inches = px / PX_PER_INCH;
        if !inches.is_finite() || inches < lo || inches > hi {
            return Err(format!(
                "the {what} in \"{s}\" is {:.1} mm; it must be from {:.0} to {:.0} mm ({fix})",
                inches * 25.4,
                lo * 25.4,
                hi * 25.4
            ));
        }
        Ok(())
    };
    check("width", width_px, WIDTH_IN)?;
    if let Some(h) = height_px {
        check("height", h, HEIGHT_IN)?;
    }
    Ok(FigureSize {
        width_px,
        height_px,
    })
}

/// usvg options with only the shipped font (no system fonts: the output must not depend on the
/// machine), built once.
fn usvg_options() -> usvg::Options<'static> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    let db = DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(FONT_TTF.to_vec());
        db.set_sans_serif_family(FONT_FAMILY);
        Arc::new(db)
    });
    usvg::Options {
        font_family: FONT_FAMILY.to_owned(),
        dpi: PX_PER_INCH as f32,
        fontdb: Arc::clone(db),
        ..usvg::Options::default()
    }
}

fn parse_svg(svg: &str) -> anyhow::Result<usvg::Tree> {
    usvg::Tree::from_str(svg, &usvg_options()).context("parsing the figure's SVG")
}

/// The SVG as a PDF whose page is the figure's size in points, with the font embedded (subset).
pub fn svg_to_pdf(svg: &str) -> anyhow::Result<Vec<u8>> {
    let tree = parse_svg(svg)?;
    // svg2pdf maps one SVG px to 72/dpi pt: 96 makes the page the SVG's physical size.
    let page = svg2pdf::PageOptions {
        dpi: PX_PER_INCH as f32,
    };
    svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page)
        .map_err(|e| anyhow!("converting to PDF: {e}"))
}

/// The SVG as a PNG of (size in inches × `dpi`) pixels, with the DPI recorded in its pHYs chunk.
pub fn svg_to_png(svg: &str, dpi: f64) -> anyhow::Result<Vec<u8>> {
    let tree = parse_svg(svg)?;
    let size = tree.size();
    let scale = dpi / PX_PER_INCH;
    let (w, h) = (
        (f64::from(size.width()) * scale).round(),
        (f64::from(size.height()) * scale).round(),
    );
    if w * h > MAX_PNG_PIXELS {
        return Err(anyhow!(
            "--dpi {dpi} gives a {w} × {h} PNG, over the {:.0} Mpx limit (fix: lower --dpi or --figure-size)",
            MAX_PNG_PIXELS / 1e6
        ));
    }
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w as u32, h as u32)
        .ok_or_else(|| anyhow!("a {w} × {h} PNG is empty (fix: raise --dpi)"))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    let transform = resvg::tiny_skia::Transform::from_scale(
        (w / f64::from(size.width())) as f32,
        (h / f64::from(size.height())) as f32,
    );
    resvg::render(&tree, transform, &mut pixmap.as_mut());
    // The background is opaque white, so premultiplied and straight RGBA are the same bytes.
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let per_metre = (dpi / 0.0254).round() as u32;
        enc.set_pixel_dims(Some(png::PixelDimensions {
            xppu: per_metre,
            yppu: per_metre,
            unit: png::Unit::Meter,
        }));
        let mut writer = enc.write_header().context("writing the PNG header")?;
        writer
            .write_image_data(pixmap.data())
            .context("writing the PNG pixels")?;
    }
    Ok(out)
}

/// Write one figure as `dir/stem.{svg,pdf,png}` per `opts.formats`; returns the paths written.
pub fn write_figure(
    dir: &Path,
    stem: &str,
    svg: &str,
    opts: &FigureOptions,
) -> anyhow::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let mut put = |ext: &str, bytes: &[u8]| -> anyhow::Result<()> {
        let path = dir.join(format!("{stem}.{ext}"));
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
        written.push(path);
        Ok(())
    };
    if opts.formats.svg {
        put("svg", svg.as_bytes())?;
    }
    if opts.formats.pdf {
        put(
            "pdf",
            &svg_to_pdf(svg).with_context(|| format!("{stem}.pdf"))?,
        )?;
    }
    if opts.formats.png {
        put(
            "png",
            &svg_to_png(svg, opts.dpi).with_context(|| format!("{stem}.png"))?,
        )?;
    }
    Ok(written)
}
