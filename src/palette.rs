//! The project's one colour palette, as plain `[r, g, b]` bytes so that the core-level figures
//! (CLI, no GUI crate) and the app's theme (which wraps these in `egui::Color32`) agree: follower
//! `i` has the same colour in the 3D view, the app's plots and every exported figure.
//!
//! The first followers take Okabe & Ito's colour-blind-safe set (without its black, which marks
//! hulls, and its yellow, which vanishes on white paper), continued with four colours from Paul
//! Tol's "muted" scheme. Every entry is dark enough to read on white in greyscale (contrast ≥
//! 2:1 against white), and neighbours in the list alternate between lighter and darker greys, so
//! followers 1–5 of the paper stay apart in a greyscale print. Beyond the list, hues are spread by
//! the golden ratio at a fixed, medium lightness.

/// Named follower colours, in order of use.
pub const FOLLOWER_PALETTE: [[u8; 3]; 10] = [
    [0x00, 0x72, 0xb2], // blue           (relative luminance 0.15)
    [0xe6, 0x9f, 0x00], // orange         (0.42)
    [0xd5, 0x5e, 0x00], // vermillion     (0.22)
    [0x56, 0xb4, 0xe9], // sky blue       (0.41)
    [0x00, 0x9e, 0x73], // bluish green   (0.26)
    [0x88, 0x22, 0x55], // wine           (0.07)
    [0xcc, 0x79, 0xa7], // reddish purple (0.29)
    [0x33, 0x22, 0x88], // indigo         (0.04)
    [0x44, 0xaa, 0x99], // teal           (0.32)
    [0x11, 0x77, 0x33], // green          (0.14)
];

/// The leaders' colour: a neutral grey that reads on white paper and on a dark background, and
/// that no follower colour is mistaken for.
pub const LEADER_RGB: [u8; 3] = [0x7f, 0x7f, 0x7f];
/// Hull outlines and follower markers in the figures.
pub const HULL_RGB: [u8; 3] = [0, 0, 0];
/// A condition that holds (Okabe–Ito bluish green).
pub const OK_RGB: [u8; 3] = [0x00, 0x9e, 0x73];
/// A condition that fails (Okabe–Ito vermillion, told apart from "holds" by colour-blind readers).
pub const BAD_RGB: [u8; 3] = [0xd5, 0x5e, 0x00];
/// Something that cannot be decided or is only assumed (Okabe–Ito orange).
pub const ASSUMED_RGB: [u8; 3] = [0xe6, 0x9f, 0x00];

/// Colour of follower `i` everywhere: the palette first, then golden-ratio hues for large networks.
pub fn follower_rgb(i: usize) -> [u8; 3] {
    if let Some(&c) = FOLLOWER_PALETTE.get(i) {
        return c;
    }
    let hue = (i as f64 * 0.618_033_988_75).fract();
    hsl_to_rgb(hue, 0.65, 0.42)
}

/// Colour of variant `k` of a comparison (the CLI's overlays and the app's Compare mode): the
/// follower palette's order, so the first variant (the paper's law in the presets) is blue.
pub fn variant_rgb(k: usize) -> [u8; 3] {
    FOLLOWER_PALETTE[k % FOLLOWER_PALETTE.len()]
}

/// Relative luminance (WCAG 2) of an sRGB colour, 0 (black) to 1 (white): how light it prints in
/// greyscale.
pub fn relative_luminance([r, g, b]: [u8; 3]) -> f64 {
    let lin = |c: u8| {
        let c = f64::from(c) / 255.0;
        if c <= 0.040_45 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b)
}

/// Viridis at 9 stops (matplotlib's), interpolated linearly: the sweep heatmaps' scale
/// (perceptually uniform, readable in greyscale and by colour-blind readers).
const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// Viridis at `t` in 0..1 (clamped).
pub fn viridis_rgb(t: f64) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let k = (t.floor() as usize).min(VIRIDIS.len() - 2);
    let f = t - k as f64;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let mix = |x: u8, y: u8| (f64::from(x) + f * (f64::from(y) - f64::from(x))).round() as u8;
    [mix(a[0], b[0]), mix(a[1], b[1]), mix(a[2], b[2])]
}

/// A heatmap's colour scale over the finite values shown: linear, or logarithmic when they are
/// all positive and span more than two decades (the CLI's SVG heatmaps and the app's Sweep panel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColourScale {
    /// Smallest finite value.
    pub lo: f64,
    /// Largest finite value.
    pub hi: f64,
    /// Logarithmic.
    pub log: bool,
}

impl ColourScale {
    /// The scale of `values` (non-finite ones ignored); `None` without a finite value.
    pub fn fit(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let (lo, hi) = values
            .into_iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        (lo <= hi).then_some(Self {
            lo,
            hi,
            log: lo > 0.0 && hi / lo > 100.0,
        })
    }

    /// Where `v` falls, 0 (lo) to 1 (hi); 0.5 when every value is the same.
    pub fn norm(&self, v: f64) -> f64 {
        if self.hi.partial_cmp(&self.lo) != Some(std::cmp::Ordering::Greater) {
            return 0.5;
        }
        if self.log {
            (v.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    /// The value at `t` in 0..1 (the colour bar's labels).
    pub fn value_at(&self, t: f64) -> f64 {
        if self.log {
            (self.lo.ln() + t * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + t * (self.hi - self.lo)
        }
    }
}

/// HSL (each in 0..1) to sRGB bytes.
fn hsl_to_rgb(h: f64, s: f64, l: f64) -> [u8; 3] {
    let q = if l < 0.5 {
        l * (1.0 + s)
    } else {
        l + s - l * s
    };
    let p = 2.0 * l - q;
    let channel = |t: f64| {
        let t = t.rem_euclid(1.0);
        let v = if t < 1.0 / 6.0 {
            p + (q - p) * 6.0 * t
        } else if t < 0.5 {
            q
        } else if t < 2.0 / 3.0 {
            p + (q - p) * (2.0 / 3.0 - t) * 6.0
        } else {
            p
        };
        (v * 255.0).round().clamp(0.0, 255.0) as u8
    };
    [channel(h + 1.0 / 3.0), channel(h), channel(h - 1.0 / 3.0)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_follower_colour_reads_on_white_in_greyscale_and_differs_from_the_leaders() {
        // Contrast against white ≥ 2:1 for every colour up to 200 followers; none is the leaders' grey.
        for i in 0..200 {
            let c = follower_rgb(i);
            let contrast = 1.05 / (relative_luminance(c) + 0.05);
            assert!(
                contrast >= 2.0,
                "follower {i} {c:?}: contrast {contrast:.2}"
            );
            assert_ne!(c, LEADER_RGB, "follower {i}");
        }
    }

    #[test]
    fn neighbouring_palette_colours_differ_in_grey() {
        // Adjacent entries of the named palette differ in relative luminance by at least 0.04, so
        // followers next to each other in a legend are told apart in a greyscale print.
        for w in FOLLOWER_PALETTE.windows(2) {
            let d = (relative_luminance(w[0]) - relative_luminance(w[1])).abs();
            assert!(d >= 0.04, "{:?} vs {:?}: Δ luminance {d:.3}", w[0], w[1]);
        }
    }

    #[test]
    fn viridis_gets_lighter_and_the_scale_goes_log_past_two_decades() {
        // Viridis rises monotonically in luminance (it reads in greyscale).
        let l: Vec<f64> = (0..=20)
            .map(|k| relative_luminance(viridis_rgb(f64::from(k) / 20.0)))
            .collect();
        assert!(l.windows(2).all(|w| w[1] > w[0]), "{l:?}");
        let lin = ColourScale::fit([1.0, 50.0, f64::NAN]).expect("finite values");
        assert!(!lin.log && (lin.norm(25.5) - 0.5).abs() < 1e-12);
        let log = ColourScale::fit([1e-4, 1e-1, f64::INFINITY]).expect("finite values");
        assert!(log.log && (log.norm(1e-2) - 2.0 / 3.0).abs() < 1e-12);
        assert!((log.value_at(1.0 / 3.0) - 1e-3).abs() < 1e-15);
        assert_eq!(ColourScale::fit([f64::NAN]), None);
    }
}
