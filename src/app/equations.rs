//! The Equations tab: one follower's controller written out with the current numbers — eq. (3)
//! (e1 and ė1, one row per neighbour with its weight and the values as received), then the
//! equations its law writes out for itself, so a student can see why τ is what it is.
//!
//! The numbers come from [`crate::sim::Simulation::follower_breakdown`]: the controller's own
//! functions for the selected follower and its neighbourhood, at the current state (what the next
//! step's first stage sees), so its τ is the simulation's and the cost does not grow with F. Every
//! table is a [`Section`] (eq. (3)'s from the breakdown, the rest from the law's
//! [`crate::sim::laws::Explanation`]) and is drawn by one function that does not know the law.

use super::{ContainmentApp, theme};
use crate::sim::breakdown::{Breakdown, Neighbour};
use crate::sim::laws::explain::{Gain, GainValues, Quantity, Role, Section, Sender, Term};
use crate::sim::metrics;
use crate::sim::network::Delivery;
use egui::RichText;

/// Followers listed in the selector's menu at most; beyond, a number field picks one.
const MENU_LIMIT: usize = 200;

/// The tab's state: which follower and which coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquationsPanel {
    /// The follower shown (0-based).
    pub follower: usize,
    /// The coordinate shown (`None`: every coordinate, as vectors).
    pub component: Option<usize>,
}

impl Default for EquationsPanel {
    /// The first follower and the first coordinate: one number per cell keeps the tables short
    /// (and the frame cheap); "all (vectors)" stays one click away.
    fn default() -> Self {
        Self {
            follower: 0,
            component: Some(0),
        }
    }
}

/// A number as the tab shows it: fixed point with a sign and four decimals, or three significant
/// decimals in scientific notation when it is tiny or huge.
pub fn number_text(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".to_owned()
    } else if (1e-3..1e5).contains(&a) {
        format!("{x:+.4}")
    } else {
        format!("{x:+.3e}")
    }
}

/// The coordinates `ks` of `v`, one per line, right-aligned (what a cell of the tab shows).
pub fn cell_text(v: &[f64], ks: &[usize]) -> String {
    ks.iter()
        .map(|&k| format!("{:>11}", v.get(k).map_or("–".into(), |x| number_text(*x))))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Coordinate `name` with the unit of `q`, e.g. "x [m]", "roll [N·m]".
fn with_unit(name: &str, q: Quantity) -> String {
    let linear = matches!(name, "x" | "y" | "z");
    let u = match (q, linear) {
        (Quantity::Configuration, true) => "m",
        (Quantity::Configuration, false) => "rad",
        (Quantity::Rate, true) => "m/s",
        (Quantity::Rate, false) => "rad/s",
        (Quantity::Effort, true) => "N",
        (Quantity::Effort, false) => "N·m",
        (Quantity::EffortRate, true) => "N/s",
        (Quantity::EffortRate, false) => "N·m/s",
    };
    format!("{name} [{u}]")
}

/// The gains after an equation, at the coordinates `ks`: "α2 = 0.1; diag k_s = 150, 150".
fn gains_text(gains: &[Gain], ks: &[usize]) -> String {
    gains
        .iter()
        .map(|g| {
            let v = match &g.values {
                GainValues::Scalar(x) => format!("{x}"),
                GainValues::PerCoordinate(d) => ks
                    .iter()
                    .map(|&k| format!("{}", d.get(k).copied().unwrap_or(f64::NAN)))
                    .collect::<Vec<_>>()
                    .join(", "),
            };
            match &g.note {
                Some(n) => format!("{} = {v} ({n})", g.symbol),
                None => format!("{} = {v}", g.symbol),
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn mono(s: impl Into<String>) -> RichText {
    RichText::new(s.into()).monospace()
}

/// Where a neighbour's values come from, in words.
fn delivery_text(d: Delivery, t_secs: f64) -> String {
    match d {
        Delivery::Live => "live".into(),
        Delivery::Sent { at_secs } => {
            format!(
                "sent at {at_secs:.3} s (delayed {:.0} ms)",
                (t_secs - at_secs) * 1e3
            )
        }
        Delivery::Held => "held (last message through)".into(),
    }
}

/// What every table of one follower shares: the coordinates shown and who its neighbours are.
struct Tables<'a> {
    b: &'a Breakdown,
    /// The coordinates shown.
    ks: &'a [usize],
    /// The coordinate names of q (all m).
    names: &'a [&'a str],
    /// Names of the follower neighbours, in the order of `b.followers`.
    follower_names: Vec<String>,
    /// Names of the leader neighbours, in the order of `b.leaders`.
    leader_names: Vec<String>,
    /// Whether some arc is not instant (then a "received" column says from when).
    channels: bool,
}

impl Tables<'_> {
    /// The unit column's text: one line per coordinate shown.
    fn units(&self, q: Quantity) -> String {
        let u = self
            .ks
            .iter()
            .map(|&k| with_unit(self.names.get(k).copied().unwrap_or("?"), q))
            .collect::<Vec<_>>()
            .join("\n");
        theme::plain(&u)
    }

    /// A neighbour row's name and its arc's record.
    fn sender(&self, from: Sender) -> (String, Option<&Neighbour>) {
        let (names, ns, k) = match from {
            Sender::Follower(k) => (&self.follower_names, &self.b.followers, k),
            Sender::Leader(k) => (&self.leader_names, &self.b.leaders, k),
        };
        (
            names.get(k).cloned().unwrap_or_else(|| format!("#{k}")),
            ns.get(k),
        )
    }

    /// One equation and its table: given rows, one row per neighbour, parts, the total (bold).
    fn section(&self, ui: &mut egui::Ui, id: usize, s: &Section) {
        let heading = if s.gains.is_empty() {
            s.equation.clone()
        } else {
            format!("{}   ({})", s.equation, gains_text(&s.gains, self.ks))
        };
        ui.label(RichText::new(theme::plain(&heading)).strong());
        for n in &s.notes {
            ui.label(RichText::new(theme::plain(n)).small().weak());
        }
        let wide = s.neighbours.is_some();
        egui::Grid::new(("equations_table", id))
            .striped(true)
            .spacing([10.0, 3.0])
            .show(ui, |ui| {
                ui.label(RichText::new("").small());
                ui.label(RichText::new("").small());
                let mut header = match &s.neighbours {
                    Some(n) => vec!["a_ij", n.received_header.as_str(), n.term_header.as_str()],
                    None => vec!["value"],
                };
                if wide && self.channels {
                    header.push("received");
                }
                for h in header {
                    ui.label(RichText::new(theme::plain(h)).small().strong());
                }
                ui.end_row();
                let of = |role: Role| s.terms.iter().filter(move |t| t.role == role);
                for t in of(Role::Given) {
                    self.term_row(ui, t, wide);
                }
                if let Some(n) = &s.neighbours {
                    let units = self.units(n.quantity);
                    for row in &n.rows {
                        let (who, arc) = self.sender(row.from);
                        let r = ui.label(mono(theme::plain(&who)));
                        if let Some(num) = s.number {
                            let _ = r.accessible_name(format!("{num} neighbour {who}"));
                        }
                        ui.label(mono(units.as_str()).weak());
                        ui.label(mono(format!("{:.3}", row.weight)));
                        ui.label(mono(cell_text(&row.received, self.ks)));
                        ui.label(mono(cell_text(&row.term, self.ks)));
                        if self.channels {
                            let note = arc.map_or_else(String::new, |a| {
                                delivery_text(a.delivery, self.b.t_secs)
                            });
                            ui.label(RichText::new(note).small().weak());
                        }
                        ui.end_row();
                    }
                }
                for t in of(Role::Part).chain(of(Role::Total)) {
                    self.term_row(ui, t, wide);
                }
            });
    }

    /// A row of follower i's own: a given vector sits in the received column, a part or the
    /// total in the terms column (in a table without neighbours, in its one value column).
    fn term_row(&self, ui: &mut egui::Ui, t: &Term, wide: bool) {
        let total = t.role == Role::Total;
        let bold = |r: RichText| if total { r.strong() } else { r };
        let r = ui.label(bold(mono(theme::plain(&t.symbol))));
        if !t.meaning.is_empty() {
            r.on_hover_text(theme::plain(&t.meaning));
        }
        ui.label(mono(self.units(t.quantity)).weak());
        let cells = cell_text(&t.values, self.ks);
        if wide {
            ui.label(mono(
                t.weight.map_or_else(String::new, |w| format!("{w:.3}")),
            ));
            if t.role != Role::Given {
                ui.label("");
            }
        }
        let v = ui.label(bold(mono(cells.as_str())));
        if let Some(id) = t.id {
            let _ = v.accessible_name(format!("{id} = {cells}"));
        }
        ui.end_row();
    }
}

impl ContainmentApp {
    /// The Equations side tab.
    pub(super) fn equations_tab(&mut self, ui: &mut egui::Ui) {
        let sim = self.run.sim();
        let s = sim.scenario();
        let nf = sim.num_followers();
        if nf == 0 {
            ui.label("no followers");
            return;
        }
        let p = &mut self.equations;
        p.follower = p.follower.min(nf - 1);
        let names = metrics::coordinate_names(sim);
        let m = sim.dim();
        if p.component.is_some_and(|k| k >= m) {
            p.component = Some(0);
        }
        let name_of = |i: usize| {
            s.followers
                .get(i)
                .map_or_else(|| format!("#{i}"), |f| f.name.clone())
        };
        ui.horizontal(|ui| {
            ui.label("Follower");
            if nf <= MENU_LIMIT {
                egui::ComboBox::from_id_salt("equations_follower")
                    .selected_text(name_of(p.follower))
                    .show_ui(ui, |ui| {
                        for i in 0..nf {
                            ui.selectable_value(&mut p.follower, i, name_of(i));
                        }
                    })
                    .response
                    .accessible_name("equations of follower");
            } else {
                let mut n = p.follower + 1;
                ui.add(egui::DragValue::new(&mut n).range(1..=nf))
                    .accessible_name("equations of follower");
                p.follower = n.clamp(1, nf) - 1;
                ui.label(name_of(p.follower));
            }
            ui.label("coordinate");
            let label = |c: Option<usize>| match c {
                None => "all (vectors)".to_owned(),
                Some(k) => names.get(k).copied().unwrap_or("?").to_owned(),
            };
            egui::ComboBox::from_id_salt("equations_component")
                .selected_text(label(p.component))
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut p.component, None, label(None));
                    for k in 0..m {
                        ui.selectable_value(&mut p.component, Some(k), label(Some(k)));
                    }
                })
                .response
                .accessible_name("equations coordinate");
        });
        let (i, component) = (p.follower, p.component);
        let Some(b) = sim.follower_breakdown(i) else {
            ui.label("this follower's equations cannot be evaluated");
            return;
        };
        let ks: Vec<usize> = component.map_or_else(|| (0..m).collect(), |k| vec![k]);
        let name = name_of(i);
        let scrubbed = self.scrub.is_some();
        ui.label(
            RichText::new(format!(
                "{name} at t = {:.3} s{}",
                b.t_secs,
                if scrubbed {
                    " (the live state: the history scrubber does not move these numbers)"
                } else {
                    ""
                }
            ))
            .strong(),
        );
        ui.label(
            RichText::new(format!(
                "At the state the next step starts from; computed with the controller's own functions for {name} and its neighbours. Each row adds its term; the bold row is the sum."
            ))
            .small()
            .weak(),
        );
        let names_of_leader = |l: usize| {
            s.leaders
                .get(l)
                .map_or_else(|| format!("L#{l}"), |x| x.name.clone())
        };
        let channels = b
            .followers
            .iter()
            .chain(&b.leaders)
            .any(|n| !n.channel.is_instant());
        if channels {
            ui.label(
                RichText::new("Delayed, lossy or sampled channels: each neighbour's q_j, q̇_j and message are the values received (the 'received' column says from when).")
                    .small(),
            );
        }
        let tables = Tables {
            b: &b,
            ks: &ks,
            names: &names,
            follower_names: b.followers.iter().map(|n| name_of(n.index)).collect(),
            leader_names: b.leaders.iter().map(|n| names_of_leader(n.index)).collect(),
            channels,
        };
        ui.add_space(6.0);
        for (k, s) in b.errors.iter().enumerate() {
            if k > 0 {
                ui.add_space(4.0);
            }
            tables.section(ui, k, s);
        }
        ui.add_space(6.0);
        ui.separator();
        ui.label(RichText::new(theme::plain(&b.law.title)).strong());
        if let Some(c) = &b.law.caveat {
            ui.colored_label(theme::ASSUMED, theme::plain(&format!("{name} {c}")));
        }
        for (k, s) in b.law.sections.iter().enumerate() {
            ui.add_space(4.0);
            tables.section(ui, b.errors.len() + k, s);
        }
        if sim.actuators().get(i).is_some_and(Option::is_some) {
            ui.label(
                RichText::new("τ_i is what the law commands; this follower's actuator (Vehicle tab) limits or delays what reaches the plant.")
                    .small(),
            );
        }
        show_breakdown_footer(ui, &b);
    }
}

fn show_breakdown_footer(ui: &mut egui::Ui, b: &Breakdown) {
    ui.add_space(4.0);
    ui.label(
        RichText::new(format!(
            "{} follower and {} leader neighbour(s); b_i = {:.3}. Each table's rows add up to its bold total (to the last digits: the controller may add them in another order).",
            b.followers.len(),
            b.leaders.len(),
            b.b
        ))
        .small()
        .weak(),
    );
}
