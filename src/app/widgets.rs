//! Small widgets shared by several panels.

/// The followers whose names contain `filter` (case-insensitive), as a virtual list of at most
/// `visible_rows` rows: a frame builds only the rows in view, whatever the swarm's size. `row`
/// draws follower `i`'s row.
pub fn filtered_follower_rows(
    ui: &mut egui::Ui,
    names: &[&str],
    filter: &str,
    visible_rows: f32,
    mut row: impl FnMut(&mut egui::Ui, usize),
) {
    let needle = filter.trim().to_lowercase();
    let shown: Vec<usize> = (0..names.len())
        .filter(|&i| {
            needle.is_empty()
                || names
                    .get(i)
                    .is_some_and(|n| n.to_lowercase().contains(&needle))
        })
        .collect();
    if shown.is_empty() {
        ui.label("no follower matches");
        return;
    }
    let row_h = ui.spacing().interact_size.y;
    egui::ScrollArea::vertical()
        .max_height(row_h * visible_rows)
        .show_rows(ui, row_h, shown.len(), |ui, rows| {
            for &i in shown.get(rows).unwrap_or(&[]) {
                row(ui, i);
            }
        });
}
