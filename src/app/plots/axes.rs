//! The plots' axes: grid marks on a 1–2–5 ladder and at log10 decades (egui_plot's default spacer
//! steps by powers of ten only), and their tick labels.

use egui_plot::{GridInput, GridMark};

pub(in crate::app) fn log10_clamped(v: f64) -> f64 {
    v.max(1e-12).log10()
}

/// Grid marks of a log10 axis: every decade (every k-th over more than 14 of them), and when
/// the view spans less than three decades also 2…9 × 10ⁿ (thin lines, labelled 2× and 5× only
/// when there is room). egui_plot's default spacer would put marks at 10^0.1 steps.
///
/// egui_plot labels a mark only if its `step_size` spans enough pixels, so 2× and 5× carry the
/// gap between neighbours on the 1–2–5 ladder (at least log10 2), not the 0.1 of the thin lines:
/// a view of less than a decade (‖E1‖ in the paper's first seconds) is then labelled 2× and 5×
/// rather than not at all.
pub(super) fn log_grid(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || hi - lo > 1e3 {
        return Vec::new();
    }
    let span = hi - lo;
    let step = if span > 14.0 {
        (span / 7.0).ceil()
    } else {
        1.0
    };
    let mut marks: Vec<GridMark> = ((lo / step).ceil() as i64..=(hi / step).floor() as i64)
        .map(|k| GridMark {
            value: k as f64 * step,
            step_size: step,
        })
        .collect();
    if span < 3.0 {
        for e in lo.floor() as i64..=hi.ceil() as i64 {
            for m in 2..=9 {
                let v = e as f64 + f64::from(m).log10();
                if (lo..=hi).contains(&v) {
                    marks.push(GridMark {
                        value: v,
                        step_size: if m == 2 || m == 5 {
                            LADDER_GAP_DECADES
                        } else {
                            0.1
                        },
                    });
                }
            }
        }
    }
    marks
}

/// The smallest gap between neighbours of 1, 2, 5, 10 on a log10 axis: log10 2 (and log10 10/5).
const LADDER_GAP_DECADES: f64 = std::f64::consts::LOG10_2;

/// Pixels between labelled time ticks at least (egui_plot fades x labels in from 60 to 80 px).
const TIME_LABEL_PX: f64 = 85.0;
/// Pixels between labelled ticks of a linear y axis at least (egui_plot: y labels from 20 to 30 px).
const VALUE_LABEL_PX: f64 = 32.0;

/// Grid marks on a 1–2–5 ladder: labelled steps at least `label_px` apart, thin lines in between.
/// egui_plot's default spacer steps by powers of ten only, so a narrow plot labelled nothing but 0
/// (a few seconds over 400 px on the time axis; 0…630 N over 90 px on the force axis).
fn ladder_grid(input: GridInput, label_px: f64) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    // `base_step_size` is the value spanned by 8 px (the plot's minimum grid spacing).
    let per_px = input.base_step_size / 8.0;
    if !(lo.is_finite() && hi.is_finite() && per_px > 0.0) || hi <= lo {
        return Vec::new();
    }
    let want = label_px * per_px;
    let mut decade = 10f64.powf(want.log10().floor());
    let (major, parts) = loop {
        if let Some(&(m, parts)) = [(1.0, 5.0), (2.0, 4.0), (5.0, 5.0)]
            .iter()
            .find(|(m, _)| m * decade >= want)
        {
            break (m * decade, parts);
        }
        decade *= 10.0;
    };
    let minor = major / parts;
    if (hi - lo) / minor > 10_000.0 {
        return Vec::new();
    }
    // Only marks inside the bounds: egui_plot draws the label of a mark outside them beyond the
    // plot's edge, over whatever widget is there.
    ((lo / minor).ceil() as i64..=(hi / minor).floor() as i64)
        .map(|k| {
            let major_mark = k.rem_euclid(parts as i64) == 0;
            GridMark {
                value: k as f64 * minor,
                step_size: if major_mark { major } else { minor },
            }
        })
        .collect()
}

/// The time axis's marks (see [`ladder_grid`]).
pub(super) fn time_grid(input: GridInput) -> Vec<GridMark> {
    ladder_grid(input, TIME_LABEL_PX)
}

/// A linear y axis's marks (see [`ladder_grid`]).
pub(super) fn value_grid(input: GridInput) -> Vec<GridMark> {
    ladder_grid(input, VALUE_LABEL_PX)
}

/// Tick label of the time axis and of linear y axes: as many decimals as the mark's step needs (0.5 s steps read
/// 0.5, 1.0, …; egui_plot's default rounds them by the step's nearest power of ten, so 0.5
/// printed as "0" and 1.5 as "2").
pub(super) fn time_label(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let step = mark.step_size.abs();
    if step > 0.0 && step < 1e-3 {
        // Tiny ranges (hull distances of 1e-10 once contained): "0.000000000" for every mark
        // says nothing, a mantissa and exponent do.
        return if mark.value.abs() < 0.5 * step {
            "0".to_owned()
        } else {
            format!("{:.1e}", mark.value)
        };
    }
    let decimals = if step >= 1.0 || step == 0.0 {
        0
    } else {
        (-step.log10().floor()).clamp(0.0, 9.0) as usize
    };
    format!("{:.*}", decimals, mark.value)
}

/// Tick label of a log10 axis at `mark` (see [`log_grid`]): 10ⁿ at decades, 2×10ⁿ and 5×10ⁿ
/// between them, nothing elsewhere.
pub(super) fn log_axis(mark: GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let v = mark.value;
    let e = v.round();
    if (v - e).abs() < 1e-9 {
        return crate::ticks::decade_label(e as i32);
    }
    let e0 = v.floor();
    let mantissa = 10f64.powf(v - e0);
    let k = mantissa.round();
    if (mantissa - k).abs() < 1e-6 && (k == 2.0 || k == 5.0) {
        format!("{k}×{}", crate::ticks::decade_label(e0 as i32))
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The marks of `grid` over `bounds` drawn `px` pixels wide, and the values of the labelled
    /// ones (a step at least `label_px` wide).
    fn marks_over(
        grid: fn(GridInput) -> Vec<GridMark>,
        bounds: (f64, f64),
        px: f64,
        label_px: f64,
    ) -> (Vec<GridMark>, Vec<f64>) {
        let per_px = (bounds.1 - bounds.0) / px;
        let marks = grid(GridInput {
            bounds,
            base_step_size: 8.0 * per_px,
        });
        let labelled = marks
            .iter()
            .filter(|m| m.step_size / per_px >= label_px)
            .map(|m| m.value)
            .collect();
        (marks, labelled)
    }

    #[test]
    fn time_axes_label_a_1_2_5_ladder_at_least_85_px_apart() {
        // 7.75 s over 400 px (the browser's layout that labelled only "0"): 1 s is 52 px, so the
        // labelled step is 2 s (103 px), with thin lines every 0.5 s.
        let per_px = 7.75 / 400.0;
        let (marks, labelled) = marks_over(time_grid, (0.0, 7.75), 400.0, TIME_LABEL_PX);
        assert_eq!(labelled, [0.0, 2.0, 4.0, 6.0]);
        // Nothing outside the bounds (egui_plot would draw its label beyond the plot's edge).
        assert!(marks.iter().all(|m| (0.0..=7.75).contains(&m.value)));
        // 2 s over 400 px: 0.5 s steps, labelled with their decimal.
        let marks = time_grid(GridInput {
            bounds: (0.0, 2.0),
            base_step_size: 8.0 * 2.0 / 400.0,
        });
        let r = 0.0..=2.0;
        let texts: Vec<String> = marks
            .iter()
            .filter(|m| m.step_size >= 0.5)
            .map(|m| time_label(*m, &r))
            .collect();
        assert_eq!(texts, ["0.0", "0.5", "1.0", "1.5", "2.0"]);
        assert!(marks.iter().any(|m| (m.value - 0.5).abs() < 1e-12));
        // Unlabelled marks are closer than egui_plot's 60 px label threshold.
        assert!(
            marks
                .iter()
                .filter(|m| m.step_size / per_px < TIME_LABEL_PX)
                .all(|m| m.step_size / per_px < 60.0)
        );
        // An hour over 1,000 px: 500 s steps (139 px).
        let (_, labelled) = marks_over(time_grid, (0.0, 3600.0), 1000.0, TIME_LABEL_PX);
        assert_eq!(labelled.get(1), Some(&500.0));
    }

    #[test]
    fn linear_y_axes_label_more_than_zero() {
        // 0…630 N over 90 px (a force plot): labels at 0 and 500, 1–2–5 steps ≥ 32 px apart.
        let (marks, labelled) = marks_over(value_grid, (0.0, 630.0), 90.0, VALUE_LABEL_PX);
        assert_eq!(labelled, [0.0, 500.0]);
        let r = 0.0..=630.0;
        assert_eq!(time_label(marks[5], &r), "500");
        // 0…1.2e-10 (hull distances once contained): distinct labels, not "0.000000000" twice.
        let per_px = 1.2e-10 / 90.0;
        let marks = value_grid(GridInput {
            bounds: (0.0, 1.2e-10),
            base_step_size: 8.0 * per_px,
        });
        let r = 0.0..=1.2e-10;
        let texts: Vec<String> = marks
            .iter()
            .filter(|m| m.step_size / per_px >= VALUE_LABEL_PX)
            .map(|m| time_label(*m, &r))
            .collect();
        assert_eq!(texts, ["0", "5.0e-11", "1.0e-10"]);
    }

    #[test]
    fn a_log_axis_of_less_than_a_decade_still_has_labels_egui_plot_shows() {
        // ‖E1‖ of the paper's first 8 s: 10^0.05 … 10^0.72 over a 90 px plot. No decade is in
        // view, so the 2× and 5× marks must be labelled and spaced widely enough (by their step
        // size) for egui_plot to draw their labels: it hides labels under 20 px and fades them
        // in up to 30 px.
        let (lo, hi, px) = (0.05, 0.72, 90.0);
        let per_px = (hi - lo) / px;
        let marks = log_grid(GridInput {
            bounds: (lo, hi),
            base_step_size: 8.0 * per_px,
        });
        let r = lo..=hi;
        let shown: Vec<String> = marks
            .iter()
            .filter(|m| m.step_size / per_px >= 30.0)
            .map(|m| log_axis(*m, &r))
            .filter(|l| !l.is_empty())
            .collect();
        assert_eq!(shown, ["2×10⁰", "5×10⁰"]);
    }

    #[test]
    fn log_axes_are_labelled_at_decades_not_at_tenth_decades() {
        // Seven decades: a mark (and a 10ⁿ label) at every decade and nothing in between.
        let marks = log_grid(GridInput {
            bounds: (-6.3, 1.2),
            base_step_size: 0.01,
        });
        let values: Vec<f64> = marks.iter().map(|m| m.value).collect();
        assert_eq!(values, (-6..=1).map(f64::from).collect::<Vec<_>>());
        let r = -6.3..=1.2;
        let labels: Vec<String> = marks.iter().map(|m| log_axis(*m, &r)).collect();
        assert_eq!(labels[0], "10⁻⁶");
        assert_eq!(labels[6], "10⁰");
        assert_eq!(labels[7], "10¹");
        // Less than a decade and a half: 2× and 5× ticks are labelled, 3×, 4×, … are not.
        let marks = log_grid(GridInput {
            bounds: (-1.1, 0.2),
            base_step_size: 0.001,
        });
        let r = -1.1..=0.2;
        let labelled: Vec<String> = marks
            .iter()
            .map(|m| log_axis(*m, &r))
            .filter(|l| !l.is_empty())
            .collect();
        for want in ["10⁻¹", "10⁰", "2×10⁻¹", "5×10⁻¹"] {
            assert!(labelled.iter().any(|l| l == want), "{want} in {labelled:?}");
        }
        assert!(!labelled.iter().any(|l| l.starts_with('3')), "{labelled:?}");
    }
}
