//! The channel sliders: delay, loss and sampling for every edge or for one, applied to the
//! running simulation at once (what is in flight stays in flight).

use super::{ChannelField, TopologyEditor};
use crate::sim::Run;
use egui::RichText;

/// Largest delay the slider offers [s] (a scenario file may give more).
const MAX_DELAY_SECS: f64 = 0.5;

/// Draw the channel sliders; returns whether an edit was applied.
pub fn channel_ui(ui: &mut egui::Ui, run: &mut Run, ed: &mut TopologyEditor) -> bool {
    let mut changed = false;
    egui::CollapsingHeader::new("Channels: delay, loss, sampling")
        .id_salt("channels")
        .default_open(true)
        .show(ui, |ui| {
            let target = ed.channel_edge.filter(|&k| k < ed.pending.len());
            let label = match target {
                None => "all edges".to_owned(),
                Some(k) => {
                    let e = &ed.pending[k];
                    format!("edge {} {} {}", e.from, if e.directed { "→" } else { "–" }, e.to)
                }
            };
            ui.horizontal(|ui| {
                ui.label("Editing");
                ui.strong(&label);
                if target.is_some() && ui.small_button("all edges").clicked() {
                    ed.select_channel(None);
                }
            });
            let current = match target {
                None => ed.pending_network.clone(),
                Some(k) => ed.pending_network.for_edge(&ed.pending[k]),
            };
            if target.is_none() {
                ui.label(
                    RichText::new("Sliding a field here sets it on every edge (an edge's own value of it is cleared). Pick an edge's \"channel\" above to edit one.")
                        .small()
                        .weak(),
                );
            }
            let mut field = None;
            let mut delay_ms = current.delay_secs * 1e3;
            if ui
                .add(egui::Slider::new(&mut delay_ms, 0.0..=MAX_DELAY_SECS * 1e3).text("delay [ms]"))
                .on_hover_text("the receiver uses what the sender had this long ago (interpolated between steps)")
                .changed()
            {
                field = Some(ChannelField::Delay(delay_ms / 1e3));
            }
            let mut loss = current.loss_probability;
            if ui
                .add(egui::Slider::new(&mut loss, 0.0..=1.0).text("loss probability"))
                .on_hover_text("each message is dropped with this probability; the receiver holds the last one that arrived")
                .changed()
            {
                field = Some(ChannelField::Loss(loss));
            }
            let mut sampled = current.sample_rate_hz.is_some();
            let mut rate = current.sample_rate_hz.unwrap_or(50.0);
            ui.horizontal(|ui| {
                if ui.checkbox(&mut sampled, "sampled").changed() {
                    field = Some(ChannelField::Rate(sampled.then_some(rate)));
                }
                if sampled
                    && ui
                        .add(egui::Slider::new(&mut rate, 1.0..=1000.0).logarithmic(true).text("Hz"))
                        .on_hover_text("the sender transmits at this rate, held in between")
                        .changed()
                {
                    field = Some(ChannelField::Rate(Some(rate)));
                }
            });
            if let Some(k) = target {
                ui.horizontal(|ui| {
                    ui.label("down over [s]");
                    ui.add(
                        egui::TextEdit::singleline(&mut ed.down_text)
                            .hint_text("[[10, 20], [30, 35]]")
                            .desired_width(150.0),
                    )
                    .accessible_name("down intervals")
                    .on_hover_text("intervals [t0, t1) in which this edge is switched off; empty: always up");
                    if ui.button("Apply").clicked() {
                        changed |= ed.apply_down_text(run, k);
                    }
                });
                if let Some(e) = &ed.down_error {
                    ui.colored_label(crate::app::theme::BAD, crate::app::theme::plain(e));
                }
            }
            if let Some(f) = field {
                changed |= ed.set_channel(run, target, f);
            }
            let bytes = run.sim().channel_bytes();
            if bytes > 0 {
                ui.label(
                    RichText::new(format!("delay history: {:.1} kB", bytes as f64 / 1e3))
                        .small()
                        .weak(),
                );
            }
        });
    changed
}
