//! The CLI's figure files: Figs. 2–5 drawn by the core's [`crate::figures`] (the same SVG text the
//! app offers for download) and written as SVG, PDF and PNG ([`output`]); run directories read
//! back for `containment figures DIR` ([`data`]). Everything the core draws is re-exported here,
//! so `cli::figures::render_all` and `crate::figures::render_all` are one function.

pub mod data;
pub mod output;

pub use crate::figures::*;
pub use output::{
    FigureOptions, Formats, parse_dpi, parse_figure_size, parse_formats, svg_to_pdf, svg_to_png,
    write_figure,
};

use crate::sim::Run;
use std::path::Path;

/// Write Figs. 2–5 of `data` into `dir` in the formats of `opts`.
///
/// Every figure is attempted; an error names the ones that could not be written.
pub fn write_all(data: &FigureData, dir: &Path, opts: &FigureOptions) -> anyhow::Result<()> {
    let mut failed = Vec::new();
    for (stem, svg) in render_all(data, &opts.size) {
        let result = svg.and_then(|svg| write_figure(dir, stem, &svg, opts));
        if let Err(e) = result {
            failed.push(format!("{e:#}"));
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(anyhow::anyhow!("figures: {}", failed.join("; ")))
    }
}

/// Write Figs. 2–5 of a live run (what `containment run` does).
pub fn write_run(run: &Run, dir: &Path, opts: &FigureOptions) -> anyhow::Result<()> {
    write_all(&FigureData::from_run(run), dir, opts)
}
