//! Colours and visuals in one place, so a follower has the same colour in the 3D view, the plots
//! and the graph panel, in the light and the dark theme. The colours themselves come from the
//! core's [`crate::palette`], which the CLI's figures use too.

use crate::palette;
use egui::Color32;

/// `[r, g, b]` from the core palette as an egui colour.
const fn color([r, g, b]: [u8; 3]) -> Color32 {
    Color32::from_rgb(r, g, b)
}

/// The leaders' colour (a neutral grey that reads on both backgrounds; [`palette::LEADER_RGB`]).
pub const LEADER: Color32 = color(palette::LEADER_RGB);
/// A condition that holds.
pub const OK: Color32 = color(palette::OK_RGB);
/// A condition that fails.
pub const BAD: Color32 = color(palette::BAD_RGB);
/// Something that cannot be decided or is only assumed.
pub const ASSUMED: Color32 = color(palette::ASSUMED_RGB);

/// The 3D view's net-buoyancy arrows (violet, unlike the first followers' colours).
pub const BUOYANCY_ARROW: Color32 = Color32::from_rgb(0xb0, 0x50, 0xf0);
/// The 3D view's ocean-current arrows (pink).
pub const CURRENT_ARROW: Color32 = Color32::from_rgb(0xf0, 0x50, 0xa0);

/// Colour of follower `i`: the same as in the exported figures ([`palette::follower_rgb`]).
pub fn follower(i: usize) -> Color32 {
    color(palette::follower_rgb(i))
}

/// Colour of variant `k` in Compare mode (the same as in `containment compare`'s overlays).
pub fn variant(k: usize) -> Color32 {
    color(palette::variant_rgb(k))
}

/// Linear RGBA for the 3D view.
pub fn linear(c: Color32) -> [f32; 4] {
    egui::Rgba::from(c).to_array()
}

/// What the Learn tour highlights (a follower's one-hop links): yellow on the dark background,
/// magenta on the light one, unlike any follower's colour.
pub fn highlight(dark: bool) -> Color32 {
    if dark {
        Color32::from_rgb(0xff, 0xee, 0x33)
    } else {
        Color32::from_rgb(0xc8, 0x00, 0xc8)
    }
}

/// Error text colour for the current theme.
pub fn error_text(dark: bool) -> Color32 {
    if dark {
        Color32::from_rgb(0xff, 0x8a, 0x80)
    } else {
        Color32::from_rgb(0xb0, 0x1c, 0x1c)
    }
}

/// Colour for "holds" / "fails" / "cannot be decided", readable on the current background.
pub fn verdict(holds: Option<bool>, dark: bool) -> Color32 {
    match (holds, dark) {
        (Some(true), false) => Color32::from_rgb(0x1a, 0x7f, 0x1a),
        (Some(true), true) => Color32::from_rgb(0x6c, 0xd0, 0x6c),
        (Some(false), false) => Color32::from_rgb(0xb0, 0x1c, 0x1c),
        (Some(false), true) => Color32::from_rgb(0xff, 0x8a, 0x80),
        (None, false) => Color32::from_rgb(0x9a, 0x6a, 0x00),
        (None, true) => ASSUMED,
    }
}

/// χ and ν from Noto Sans (`assets/fonts/README.md`): Ubuntu-Light draws them as copies of its
/// x and v, so "χ positive definite" read "x positive definite" and ν_i read v_i.
const CHI_NU_TTF: &[u8] = include_bytes!("../../assets/fonts/NotoSans-ChiNu.ttf");

/// Let proportional text fall back to the bundled Hack font, which has the arrows, ‖, ⁻ and the
/// geometric shapes (▶ ● ◐) that Ubuntu-Light lacks, and take χ and ν from Noto Sans. Call once.
pub fn install_fonts(ctx: &egui::Context) {
    let mut fonts = egui::FontDefinitions::default();
    fonts.font_data.insert(
        "NotoSans-ChiNu".to_owned(),
        std::sync::Arc::new(egui::FontData::from_static(CHI_NU_TTF)),
    );
    if let Some(list) = fonts.families.get_mut(&egui::FontFamily::Proportional) {
        // First: a font is asked for a glyph before the ones after it, and this one has only χ, ν.
        list.insert(0, "NotoSans-ChiNu".to_owned());
        if !list.iter().any(|f| f == "Hack") {
            list.push("Hack".to_owned());
        }
    }
    ctx.set_fonts(fonts);
}

/// Text from the core, rewritten where the bundled fonts have no glyph: combining dots become
/// primes (q̇ → q', q̈ → q''), superscript letters become ^T / ^m, ℝ becomes R.
pub fn plain(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '\u{0307}' => out.push('\''),
            '\u{0308}' => out.push_str("''"),
            'ᵀ' => out.push_str("^T"),
            'ᵐ' => out.push_str("^m"),
            'Ṁ' => out.push_str("M'"),
            'Ṅ' => out.push_str("N'"),
            'ℝ' => out.push('R'),
            _ => out.push(c),
        }
    }
    out
}

/// Apply the light or dark theme with the app's spacing.
pub fn apply(ctx: &egui::Context, dark: bool) {
    ctx.set_theme(if dark {
        egui::Theme::Dark
    } else {
        egui::Theme::Light
    });
    ctx.all_styles_mut(|s| {
        s.spacing.item_spacing = egui::vec2(8.0, 5.0);
        s.spacing.button_padding = egui::vec2(6.0, 3.0);
        s.spacing.slider_width = 150.0;
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_is_distinct_for_the_first_followers() {
        // The first ten followers get ten different colours, none of them the leaders' grey.
        let cs: Vec<Color32> = (0..10).map(follower).collect();
        for (a, ca) in cs.iter().enumerate() {
            assert_ne!(*ca, LEADER);
            for cb in &cs[a + 1..] {
                assert_ne!(ca, cb);
            }
        }
        // Beyond the palette colours are still produced (no panic, opaque).
        assert_eq!(follower(5000).a(), 255);
    }

    #[test]
    fn chi_and_nu_do_not_look_like_x_and_v_and_lines_keep_their_height() {
        // Property: with the app's fonts, χ and ν are drawn with other pixels than x and v, χ
        // descends below the baseline (x does not), and a row of text is as high as with
        // Ubuntu-Light alone (the first font of a family sets its line metrics).
        let row_height = |install: &dyn Fn(&egui::Context)| {
            let ctx = egui::Context::default();
            install(&ctx);
            // A frame loads the fonts; its texture upload goes nowhere here.
            ctx.run_ui(egui::RawInput::default(), |_| {})
                .textures_delta
                .clear();
            let h = ctx.fonts_mut(|f| f.row_height(&egui::FontId::proportional(14.0)));
            (ctx, h)
        };
        let (_, ubuntu) = row_height(&|_| {});
        let (ctx, ours) = row_height(&install_fonts);
        assert_eq!(ours, ubuntu);
        let glyph = |c: char| {
            let galley = ctx.fonts_mut(|f| {
                f.layout_no_wrap(
                    c.to_string(),
                    egui::FontId::proportional(14.0),
                    Color32::WHITE,
                )
            });
            galley.rows[0].glyphs[0]
        };
        let (chi, x, nu, v) = (glyph('χ'), glyph('x'), glyph('ν'), glyph('v'));
        let atlas = ctx.fonts(|f| f.image());
        let pixels = |g: &egui::epaint::text::Glyph| -> Vec<Color32> {
            let ([x0, y0], [x1, y1]) = (g.uv_rect.min, g.uv_rect.max);
            (y0..y1)
                .flat_map(|y| (x0..x1).map(move |x| (x as usize, y as usize)))
                .map(|(x, y)| atlas[(x, y)])
                .collect()
        };
        assert_ne!(pixels(&chi), pixels(&x), "χ is drawn as x");
        assert_ne!(pixels(&nu), pixels(&v), "ν is drawn as v");
        let bottom = |g: &egui::epaint::text::Glyph| g.uv_rect.offset.y + g.uv_rect.size.y;
        assert!(bottom(&chi) > bottom(&x) + 1.0, "χ {chi:?} vs x {x:?}");
    }

    #[test]
    fn plain_rewrites_what_the_fonts_cannot_draw() {
        // Dots over letters become primes; everything else is kept.
        assert_eq!(
            plain("q̇(0) and q̈, J⁻ᵀ, Ṅ_d, ℝᵐ, α1 > ½"),
            "q'(0) and q'', J⁻^T, N'_d, R^m, α1 > ½"
        );
    }
}
