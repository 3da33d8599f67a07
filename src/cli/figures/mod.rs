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
use crate::sim::metrics::Sample;
use std::path::Path;

/// Write Figs. 2–5 of `data` into `dir` in the formats of `opts`.
///
/// Every figure is attempted; an error names the ones that could not be written. The figures are
/// drawn two at a time, on this thread and one other (a plane figure and a time figure each, which
/// take about as long).
pub fn write_all(data: &FigureData, dir: &Path, opts: &FigureOptions) -> anyhow::Result<()> {
    let write = |k: usize| {
        let (stem, svg) = render_figure(data, &opts.size, k);
        svg.and_then(|svg| write_figure(dir, stem, &svg, opts))
    };
    let results = std::thread::scope(|scope| {
        let other = scope.spawn(|| [1, 3].map(write));
        let [fig2, fig4] = [0, 2].map(write);
        let [fig3, fig5] = other
            .join()
            .unwrap_or_else(|_| [1, 3].map(|k| Err(anyhow::anyhow!("drawing figure #{k} failed"))));
        [fig2, fig3, fig4, fig5]
    });
    let failed: Vec<String> = results
        .into_iter()
        .filter_map(|r| r.err().map(|e| format!("{e:#}")))
        .collect();
    if failed.is_empty() {
        Ok(())
    } else {
        Err(anyhow::anyhow!("figures: {}", failed.join("; ")))
    }
}

/// Write Figs. 2–5 of a live run.
pub fn write_run(run: &Run, dir: &Path, opts: &FigureOptions) -> anyhow::Result<()> {
    write_run_from(run, None, dir, opts)
}

/// Write Figs. 2–5 of a live run (what `containment run` does), drawing `collected` when it holds
/// the run's whole history (every sample recorded, in order, and none thinned out).
pub fn write_run_from(
    run: &Run,
    collected: Option<Vec<FigureSample>>,
    dir: &Path,
    opts: &FigureOptions,
) -> anyhow::Result<()> {
    let data = match collected {
        Some(samples)
            if run.recorder().stride() == 1 && samples.len() == run.recorder().samples().len() =>
        {
            FigureData::of_run(run, samples)
        }
        _ => FigureData::from_run(run),
    };
    write_all(&data, dir, opts)
}

/// What the figures draw, copied from a run's samples as they go by (on the thread that writes
/// trajectory.csv), so that no copy of the history is made after the run; given up once it holds
/// more than `budget` bytes, where the figures are drawn from the run's (thinned) history instead.
pub struct Collector {
    samples: Option<Vec<FigureSample>>,
    bytes: usize,
    budget: usize,
    dim: usize,
    num_followers: usize,
}

impl Collector {
    /// A collector for `run`'s samples, holding at most `budget` bytes.
    pub fn new(run: &Run, budget: usize) -> Self {
        Self {
            samples: Some(Vec::new()),
            bytes: 0,
            budget,
            dim: run.sim().dim(),
            num_followers: run.sim().num_followers(),
        }
    }

    /// Take what the figures draw of `s`.
    pub fn push(&mut self, s: &Sample) {
        let Some(samples) = &mut self.samples else {
            return;
        };
        let f = FigureSample::from_sample(s, self.dim, self.num_followers);
        self.bytes += f.bytes();
        if self.bytes > self.budget {
            self.samples = None;
        } else {
            samples.push(f);
        }
    }

    /// The samples taken, unless the budget ran out.
    pub fn into_samples(self) -> Option<Vec<FigureSample>> {
        self.samples
    }
}
