//! Legends: keys (a line, a marker, a band or a note with its label) laid out in a column beside
//! a plot (Figs. 2 and 3) or in centred rows above one (Figs. 4 and 5).

use super::*;

/// One entry of a legend.
pub(super) enum Key {
    /// A line of the colour and width [px].
    Line(RGBColor, f64, String),
    /// A line at reduced opacity.
    FaintLine(RGBColor, String),
    Square(String),
    Circle(String),
    Outline(String),
    Band(String),
    Text(String),
}

impl Key {
    pub(super) fn label(&self) -> &str {
        match self {
            Key::Line(_, _, s)
            | Key::FaintLine(_, s)
            | Key::Square(s)
            | Key::Circle(s)
            | Key::Outline(s)
            | Key::Band(s)
            | Key::Text(s) => s,
        }
    }

    /// Width of the key with its label [canvas units].
    pub(super) fn width(&self) -> i32 {
        let t = text_width(self.label(), LEGEND_PT);
        if matches!(self, Key::Text(_)) {
            t
        } else {
            u(KEY_SYMBOL_W + 2.0) + t
        }
    }
}

/// Width of a legend key's symbol box [px].
pub(super) const KEY_SYMBOL_W: f64 = 24.0;

/// Draw a legend key's symbol in the `KEY_SYMBOL_W`-wide box starting at `(x, y)` (vertical centre).
pub(super) fn draw_key_symbol(area: &Area, key: &Key, x: i32, y: i32) -> Res {
    let (x0, x1) = (x, x + u(KEY_SYMBOL_W - 4.0));
    let xm = (x0 + x1) / 2;
    let d = u;
    match key {
        Key::Line(c, w, _) => area.draw(&PathElement::new(
            vec![(x0, y), (x1, y)],
            c.stroke_width(uw(w + 1.0)),
        )),
        Key::FaintLine(c, _) => area.draw(&PathElement::new(
            vec![(x0, y), (x1, y)],
            c.mix(0.55).stroke_width(uw(2.0)),
        )),
        Key::Square(_) => area.draw(&Rectangle::new(
            [(xm - d(4.0), y - d(4.0)), (xm + d(4.0), y + d(4.0))],
            HULL_BLACK.filled(),
        )),
        Key::Circle(_) => area.draw(&Circle::new(
            (xm, y),
            uw(5.0),
            AXIS_GREY.stroke_width(uw(2.0)),
        )),
        // A closed path, not a Rectangle: plotters' SVG <rect> has no stroke-width, which on the
        // fine canvas would leave a 1/20 px outline.
        Key::Outline(_) => {
            let (l, r, t, b) = (x0 + d(2.0), x1 - d(2.0), y - d(6.0), y + d(6.0));
            area.draw(&PathElement::new(
                vec![(l, t), (r, t), (r, b), (l, b), (l, t)],
                HULL_BLACK.stroke_width(uw(1.5)),
            ))
        }
        Key::Band(_) => area.draw(&Rectangle::new(
            [(x0, y - d(6.0)), (x1, y + d(6.0))],
            BAND_GREY.filled(),
        )),
        Key::Text(_) => Ok(()),
    }
}

/// Follower keys: the first [`LEGEND_MAX`] by name, then "+N more".
pub(super) fn follower_keys(f: &Fig) -> Vec<Key> {
    let mut keys: Vec<Key> = f
        .followers
        .iter()
        .take(LEGEND_MAX)
        .enumerate()
        .map(|(i, n)| Key::Line(follower_color(i), 2.0, n.clone()))
        .collect();
    if f.nf > LEGEND_MAX {
        keys.push(Key::Text(format!("+{} more", f.nf - LEGEND_MAX)));
    }
    keys
}

pub(super) fn draw_key(area: &Area, key: &Key, x: i32, y: i32) -> Res {
    draw_key_symbol(area, key, x, y)?;
    let tx = if matches!(key, Key::Text(_)) {
        x
    } else {
        x + u(KEY_SYMBOL_W + 2.0)
    };
    area.draw(&Text::new(
        key.label().to_string(),
        (tx, y),
        font(LEGEND_PT).pos(Pos::new(HPos::Left, VPos::Center)),
    ))
}

/// Width of a vertical legend of `groups` [canvas units], margins included.
pub(super) fn legend_column_width(groups: &[Vec<Key>]) -> i32 {
    let widest = groups.iter().flatten().map(Key::width).max().unwrap_or(0);
    (widest + u(16.0)).clamp(u(110.0), u(220.0))
}

/// A vertical legend in `area` (the right-hand column of Figs. 2 and 3).
pub(super) fn legend_column(area: &Area, groups: &[Vec<Key>], top: i32) -> Res {
    let mut y = top;
    let x = u(8.0);
    for (g, keys) in groups.iter().enumerate() {
        if g > 0 {
            y += u(10.0);
        }
        for key in keys {
            draw_key(area, key, x, y)?;
            y += u(LEGEND_ROW_H);
        }
    }
    Ok(())
}

/// Lay out keys in centred rows no wider than `width`; returns rows of (key index, x offset) and
/// the row's width.
pub(super) fn legend_rows(keys: &[Key], width: i32) -> Vec<(Vec<(usize, i32)>, i32)> {
    let gap = u(16.0);
    let mut rows: Vec<(Vec<(usize, i32)>, i32)> = Vec::new();
    for (k, key) in keys.iter().enumerate() {
        let w = key.width();
        match rows.last_mut() {
            Some(row) if row.1 + gap + w <= width => {
                row.0.push((k, row.1 + gap));
                row.1 += gap + w;
            }
            _ => rows.push((vec![(k, 0)], w)),
        }
    }
    rows
}

/// Height a horizontal legend of `keys` takes in a figure of width `width` [canvas units].
pub(super) fn legend_row_height(keys: &[Key], width: i32) -> i32 {
    legend_rows(keys, width - u(40.0)).len().max(1) as i32 * u(LEGEND_ROW_H)
}

/// A horizontal legend centred at the top of `area`, starting at `top`.
pub(super) fn legend_row(area: &Area, keys: &[Key], top: i32) -> Res {
    let (w, _) = area.dim_in_pixel();
    let w = w as i32;
    for (r, (items, row_w)) in legend_rows(keys, w - u(40.0)).iter().enumerate() {
        let x0 = (w - row_w) / 2;
        let y = top + r as i32 * u(LEGEND_ROW_H) + u(LEGEND_ROW_H) / 2;
        for &(k, dx) in items {
            if let Some(key) = keys.get(k) {
                draw_key(area, key, x0 + dx, y)?;
            }
        }
    }
    Ok(())
}
