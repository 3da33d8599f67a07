//! The Equations tab: one follower's controller written out with the current numbers — eq. (3)
//! (e1 and ė1, one row per neighbour with its weight and the values as received), e2, and the
//! law's own equations (the paper's (8)–(9), or the PD / sliding-mode baseline's), so a student
//! can see why τ is what it is.
//!
//! The numbers come from [`crate::sim::Simulation::follower_breakdown`]: the controller's own
//! functions for the selected follower and its neighbourhood, at the current state (what the next
//! step's first stage sees), so its τ is the simulation's and the cost does not grow with F.

use super::{ContainmentApp, theme};
use crate::sim::breakdown::{Breakdown, LawTerms, Neighbour};
use crate::sim::metrics;
use crate::sim::network::Delivery;
use egui::RichText;

/// Followers listed in the selector's menu at most; beyond, a number field picks one.
const MENU_LIMIT: usize = 200;

/// The tab's state: which follower and which coordinate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EquationsPanel {
    /// The follower shown (0-based).
    pub follower: usize,
    /// The coordinate shown (`None`: every coordinate, as vectors).
    pub component: Option<usize>,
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

/// What a table's numbers measure, for its unit column.
#[derive(Clone, Copy)]
enum Unit {
    /// q, e1: m or rad.
    Q,
    /// q̇, ė1, e2: m/s or rad/s.
    Qd,
    /// τ, s, ν: N or N·m.
    Tau,
    /// ν̇, p: N/s or N·m/s.
    TauRate,
}

/// Coordinate `name` with its unit, e.g. "x [m]", "roll [N·m]".
fn with_unit(name: &str, unit: Unit) -> String {
    let linear = matches!(name, "x" | "y" | "z");
    let u = match (unit, linear) {
        (Unit::Q, true) => "m",
        (Unit::Q, false) => "rad",
        (Unit::Qd, true) => "m/s",
        (Unit::Qd, false) => "rad/s",
        (Unit::Tau, true) => "N",
        (Unit::Tau, false) => "N·m",
        (Unit::TauRate, true) => "N/s",
        (Unit::TauRate, false) => "N·m/s",
    };
    format!("{name} [{u}]")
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

/// The grid of one sum: a header, one row per term, the total.
struct Sum<'a> {
    id: &'a str,
    ks: &'a [usize],
    /// The coordinate names of q (all m).
    names: &'a [&'a str],
    unit: Unit,
    /// Column titles after the first ("term" names) column.
    header: &'a [&'a str],
}

impl Sum<'_> {
    fn show(&self, ui: &mut egui::Ui, body: impl FnOnce(&mut Rows<'_, '_>)) {
        egui::Grid::new(self.id)
            .striped(true)
            .spacing([10.0, 3.0])
            .show(ui, |ui| {
                ui.label(RichText::new("").small());
                ui.label(RichText::new("").small());
                for h in self.header {
                    ui.label(RichText::new(theme::plain(h)).small().strong());
                }
                ui.end_row();
                let units = self
                    .ks
                    .iter()
                    .map(|&k| with_unit(self.names.get(k).copied().unwrap_or("?"), self.unit))
                    .collect::<Vec<_>>()
                    .join("\n");
                let mut rows = Rows {
                    ui,
                    ks: self.ks,
                    units: theme::plain(&units),
                };
                body(&mut rows);
            });
    }
}

struct Rows<'a, 'b> {
    ui: &'a mut egui::Ui,
    ks: &'b [usize],
    /// The unit column's text (one line per coordinate shown).
    units: String,
}

impl Rows<'_, '_> {
    /// A row: `name` (its accessible name `access`, if given), then plain text cells and vectors.
    fn row(&mut self, name: &str, access: Option<String>, cells: &[Cell<'_>]) {
        let r = self.ui.label(mono(theme::plain(name)));
        if let Some(a) = access {
            let _ = r.accessible_name(a);
        }
        self.ui.label(RichText::new(&self.units).monospace().weak());
        for c in cells {
            match c {
                Cell::Text(t) => {
                    self.ui.label(mono(theme::plain(t)));
                }
                Cell::Vector(v) => {
                    self.ui.label(mono(cell_text(v, self.ks)));
                }
                Cell::Note(t) => {
                    self.ui.label(RichText::new(theme::plain(t)).small().weak());
                }
            }
        }
        self.ui.end_row();
    }

    /// The total row, strong.
    fn total(&mut self, name: &str, pad: usize, v: &[f64], access: &str) {
        self.ui.label(mono(theme::plain(name)).strong());
        self.ui.label(RichText::new(&self.units).monospace().weak());
        for _ in 0..pad {
            self.ui.label("");
        }
        let _ = self
            .ui
            .label(mono(cell_text(v, self.ks)).strong())
            .accessible_name(format!("{access} = {}", cell_text(v, self.ks)));
        self.ui.end_row();
    }
}

enum Cell<'a> {
    Text(String),
    Vector(&'a [f64]),
    Note(String),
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
            p.component = None;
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
        let own_row = format!("i = {name}");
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
        let rows_of = |ns: &'_ [Neighbour], leader: bool| -> Vec<(String, Neighbour)> {
            ns.iter()
                .map(|n| {
                    let who = if leader {
                        names_of_leader(n.index)
                    } else {
                        name_of(n.index)
                    };
                    (who, n.clone())
                })
                .collect()
        };
        let neighbours: Vec<(String, Neighbour)> = rows_of(&b.followers, false)
            .into_iter()
            .chain(rows_of(&b.leaders, true))
            .collect();
        let received = |n: &Neighbour| {
            if channels {
                Cell::Note(delivery_text(n.delivery, b.t_secs))
            } else {
                Cell::Text(String::new())
            }
        };
        let mut header_q = vec!["a_ij", "q_j (received)", "a_ij (q_i − q_j)"];
        let mut header_qd = vec!["a_ij", "q̇_j (received)", "a_ij (q̇_i − q̇_j)"];
        if channels {
            header_q.push("received");
            header_qd.push("received");
        }

        ui.add_space(6.0);
        ui.label(
            RichText::new(theme::plain(
                "(3)  e1_i = Σ_j a_ij (q_i − q_j)   (followers and leaders j)",
            ))
            .strong(),
        );
        Sum {
            id: "eq3",
            names: &names,
            unit: Unit::Q,
            ks: &ks,
            header: &header_q,
        }
        .show(ui, |r| {
            r.row(
                &own_row,
                None,
                &[Cell::Text(String::new()), Cell::Vector(&b.q)],
            );
            for (who, n) in &neighbours {
                r.row(
                    who,
                    Some(format!("(3) neighbour {who}")),
                    &[
                        Cell::Text(format!("{:.3}", n.weight)),
                        Cell::Vector(&n.q),
                        Cell::Vector(&n.e1_term),
                        received(n),
                    ],
                );
            }
            r.total("e1_i", 2, &b.e1, "e1_i");
        });
        ui.add_space(4.0);
        ui.label(RichText::new(theme::plain("ė1_i = Σ_j a_ij (q̇_i − q̇_j)")).strong());
        Sum {
            id: "eq3dot",
            names: &names,
            unit: Unit::Qd,
            ks: &ks,
            header: &header_qd,
        }
        .show(ui, |r| {
            r.row(
                &own_row,
                None,
                &[Cell::Text(String::new()), Cell::Vector(&b.qd)],
            );
            for (who, n) in &neighbours {
                r.row(
                    who,
                    None,
                    &[
                        Cell::Text(format!("{:.3}", n.weight)),
                        Cell::Vector(&n.qd),
                        Cell::Vector(&n.e1_dot_term),
                        received(n),
                    ],
                );
            }
            r.total("ė1_i", 2, &b.e1_dot, "e1_dot_i");
        });
        ui.add_space(6.0);
        let law = sim.laws().get(i);
        match (&b.terms, law) {
            (
                LawTerms::Paper {
                    e2,
                    s: si,
                    p: pi,
                    nu,
                    leader_tau,
                    leader_nu_dot,
                    rows,
                },
                Some(crate::sim::laws::Law::Paper(g)),
            ) => {
                let stride = b.followers.first().map_or(0, |n| n.message.len());
                let alpha1_e1: Vec<f64> = b.e1.iter().map(|x| g.alpha1 * x).collect();
                ui.label(
                    RichText::new(theme::plain(&format!(
                        "e2_i = ė1_i + α1 e1_i   (α1 = {})",
                        g.alpha1
                    )))
                    .strong(),
                );
                Sum {
                    id: "eq5",
                    names: &names,
                    unit: Unit::Qd,
                    ks: &ks,
                    header: &["value"],
                }
                .show(ui, |r| {
                    r.row("ė1_i", None, &[Cell::Vector(&b.e1_dot)]);
                    r.row("α1 e1_i", None, &[Cell::Vector(&alpha1_e1)]);
                    r.total("e2_i", 0, e2, "e2_i");
                });
                ui.label(
                    RichText::new(theme::plain(&format!(
                        "{name} transmits s_i = (k_s,i + I) e2_i and p_i = α2 s_i + χ_i Sgn(e2_i)   (α2 = {}, diag k_s = {}, χ = {})",
                        g.alpha2,
                        diag_text(&g.k_s(), m, &ks),
                        ks.iter().map(|&k| format!("{}", g.chi.get(k).copied().unwrap_or(f64::NAN))).collect::<Vec<_>>().join(", ")
                    )))
                    .small(),
                );
                Sum {
                    id: "eq_sp",
                    names: &names,
                    unit: Unit::Tau,
                    ks: &ks,
                    header: &["value"],
                }
                .show(ui, |r| {
                    r.row("s_i", None, &[Cell::Vector(si)]);
                    r.row("p_i", None, &[Cell::Vector(pi)]);
                });
                ui.add_space(4.0);
                ui.label(
                    RichText::new(
                        "(8)  τ_i = Σ_j a_ij (s_j − s_i) − b_i s_i + ν_i   (follower neighbours j)",
                    )
                    .strong(),
                );
                let mut h8 = vec!["a_ij", "s_j (received)", "a_ij (s_j − s_i)"];
                if channels {
                    h8.push("received");
                }
                Sum {
                    id: "eq8",
                    names: &names,
                    unit: Unit::Tau,
                    ks: &ks,
                    header: &h8,
                }
                .show(ui, |r| {
                    for ((who, n), row) in neighbours.iter().zip(rows) {
                        let sj = n.message.get(..m.min(stride)).unwrap_or(&[]);
                        r.row(
                            who,
                            Some(format!("(8) neighbour {who}")),
                            &[
                                Cell::Text(format!("{:.3}", n.weight)),
                                Cell::Vector(sj),
                                Cell::Vector(&row.tau_term),
                                received(n),
                            ],
                        );
                    }
                    r.row(
                        "−b_i s_i",
                        None,
                        &[
                            Cell::Text(format!("{:.3}", b.b)),
                            Cell::Text(String::new()),
                            Cell::Vector(leader_tau),
                        ],
                    );
                    r.row(
                        "ν_i",
                        None,
                        &[
                            Cell::Text(String::new()),
                            Cell::Text(String::new()),
                            Cell::Vector(nu),
                        ],
                    );
                    r.total("τ_i", 2, &b.tau, "tau_i");
                });
                ui.add_space(4.0);
                ui.label(
                    RichText::new(theme::plain("(9)  ν̇_i = Σ_j a_ij (p_j − p_i) − b_i p_i"))
                        .strong(),
                );
                ui.label(
                    RichText::new(theme::plain(
                        "a_ij (p_j − p_i) = a_ij((k_s,j+I)α2_j e2_j − (k_s,i+I)α2_i e2_i) + a_ij(χ_j Sgn(e2_j) − χ_i Sgn(e2_i)), the paper's two sums; ν_i is the integral of ν̇_i.",
                    ))
                    .small()
                    .weak(),
                );
                let mut h9 = vec!["a_ij", "p_j (received)", "a_ij (p_j − p_i)"];
                if channels {
                    h9.push("received");
                }
                Sum {
                    id: "eq9",
                    names: &names,
                    unit: Unit::TauRate,
                    ks: &ks,
                    header: &h9,
                }
                .show(ui, |r| {
                    for ((who, n), row) in neighbours.iter().zip(rows) {
                        let pj = n.message.get(m..(2 * m).min(stride)).unwrap_or(&[]);
                        r.row(
                            who,
                            None,
                            &[
                                Cell::Text(format!("{:.3}", n.weight)),
                                Cell::Vector(pj),
                                Cell::Vector(&row.nu_dot_term),
                                received(n),
                            ],
                        );
                    }
                    r.row(
                        "−b_i p_i",
                        None,
                        &[
                            Cell::Text(format!("{:.3}", b.b)),
                            Cell::Text(String::new()),
                            Cell::Vector(leader_nu_dot),
                        ],
                    );
                    r.total("ν̇_i", 2, &b.z_dot, "nu_dot_i");
                });
            }
            (LawTerms::Pd { kp_e1, kd_e1_dot }, Some(crate::sim::laws::Law::Pd(g))) => {
                not_the_paper(ui, &name, "the PD baseline");
                ui.label(
                    RichText::new(theme::plain(&format!(
                        "τ_i = −k_p e1_i − k_d ė1_i   (diag k_p = {}, diag k_d = {})",
                        diag_text(&g.k_p, m, &ks),
                        diag_text(&g.k_d, m, &ks)
                    )))
                    .strong(),
                );
                let neg = |v: &[f64]| v.iter().map(|x| -x).collect::<Vec<f64>>();
                let (p, d) = (neg(kp_e1), neg(kd_e1_dot));
                Sum {
                    id: "eq_pd",
                    names: &names,
                    unit: Unit::Tau,
                    ks: &ks,
                    header: &["value"],
                }
                .show(ui, |r| {
                    r.row("−k_p e1_i", None, &[Cell::Vector(&p)]);
                    r.row("−k_d ė1_i", None, &[Cell::Vector(&d)]);
                    r.total("τ_i", 0, &b.tau, "tau_i");
                });
            }
            (
                LawTerms::SlidingMode {
                    e2,
                    ks_e2,
                    switching,
                },
                Some(crate::sim::laws::Law::SlidingMode(g)),
            ) => {
                not_the_paper(ui, &name, "the sliding-mode baseline");
                let alpha1_e1: Vec<f64> = b.e1.iter().map(|x| g.alpha1 * x).collect();
                ui.label(
                    RichText::new(theme::plain(&format!(
                        "e2_i = ė1_i + α1 e1_i   (α1 = {})",
                        g.alpha1
                    )))
                    .strong(),
                );
                Sum {
                    id: "eq_sm5",
                    names: &names,
                    unit: Unit::Qd,
                    ks: &ks,
                    header: &["value"],
                }
                .show(ui, |r| {
                    r.row("ė1_i", None, &[Cell::Vector(&b.e1_dot)]);
                    r.row("α1 e1_i", None, &[Cell::Vector(&alpha1_e1)]);
                    r.total("e2_i", 0, e2, "e2_i");
                });
                ui.label(
                    RichText::new(theme::plain(&format!(
                        "τ_i = −k_s e2_i − β Sgn(e2_i)   (diag k_s = {}, β = {})",
                        diag_text(&g.k_s, m, &ks),
                        ks.iter()
                            .map(|&k| format!("{}", g.beta.get(k).copied().unwrap_or(f64::NAN)))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )))
                    .strong(),
                );
                let neg = |v: &[f64]| v.iter().map(|x| -x).collect::<Vec<f64>>();
                let (k, sw) = (neg(ks_e2), neg(switching));
                Sum {
                    id: "eq_sm",
                    names: &names,
                    unit: Unit::Tau,
                    ks: &ks,
                    header: &["value"],
                }
                .show(ui, |r| {
                    r.row("−k_s e2_i", None, &[Cell::Vector(&k)]);
                    r.row("−β Sgn(e2_i)", None, &[Cell::Vector(&sw)]);
                    r.total("τ_i", 0, &b.tau, "tau_i");
                });
            }
            _ => {
                ui.label(mono(format!("τ_i =\n{}", cell_text(&b.tau, &ks))));
            }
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

/// The diagonal of a row-major m×m matrix at coordinates `ks` (and whether it is diagonal).
fn diag_text(k: &[f64], m: usize, ks: &[usize]) -> String {
    let d: Vec<String> = ks
        .iter()
        .map(|&c| format!("{}", k.get(c * m + c).copied().unwrap_or(f64::NAN)))
        .collect();
    let full =
        (0..m).any(|r| (0..m).any(|c| r != c && k.get(r * m + c).is_some_and(|x| *x != 0.0)));
    if full {
        format!(
            "{} (not diagonal: the product mixes coordinates)",
            d.join(", ")
        )
    } else {
        d.join(", ")
    }
}

fn not_the_paper(ui: &mut egui::Ui, name: &str, law: &str) {
    ui.colored_label(
        theme::ASSUMED,
        format!("{name} runs {law}, not the paper's law: eqs. (8)–(9) do not apply; its own law is below."),
    );
}

fn show_breakdown_footer(ui: &mut egui::Ui, b: &Breakdown) {
    ui.add_space(4.0);
    ui.label(
        RichText::new(format!(
            "{} follower and {} leader neighbour(s); b_i = {:.3}. Rows add up, in this order, to the total shown.",
            b.followers.len(),
            b.leaders.len(),
            b.b
        ))
        .small()
        .weak(),
    );
}
