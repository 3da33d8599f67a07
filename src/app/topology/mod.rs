//! The live graph editor. The user edits a *pending* edge list; every edit is validated by
//! `Simulation::set_edges` (names, weights, Assumption 5). A valid list is applied at once (the
//! equilibrium rings move); an invalid one stays pending, is shown with the unreachable followers
//! named, and the running simulation keeps the last valid topology.

mod channels;
mod graph;

use super::theme;
use crate::sim::check::CheckReport;
use crate::sim::graph::Topology;
use crate::sim::network::NetworkSpec;
use crate::sim::scenario::EdgeSpec;
use crate::sim::validate::{self, Issue, Report};
use crate::sim::{Run, Scenario};
use egui::RichText;

/// Above this many nodes the graph uses one hit test instead of a widget per node.
const MAX_NODE_WIDGETS: usize = 200;
/// Above this many followers node names are not drawn.
const MAX_LABELLED: usize = 40;
/// Above this many followers the graph is summarised instead of drawn.
pub const MAX_DRAWN_GRAPH: usize = 1000;
/// Edge rows listed in the weight editor.
const MAX_EDGE_ROWS: usize = 300;

/// A node of the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Node {
    /// Leader index.
    Leader(usize),
    /// Follower index.
    Follower(usize),
}

/// Result of the last attempt to apply the pending edges.
#[derive(Clone, Debug, PartialEq)]
pub enum EditStatus {
    /// Nothing edited since the scenario was loaded.
    Unchanged,
    /// Applied to the running simulation (with any warnings).
    Applied(Vec<Issue>),
    /// Refused: the running simulation keeps its topology.
    Refused(Report),
    /// The edit itself was not allowed (e.g. two leaders).
    Rejected(String),
}

/// The editor's state.
#[derive(Clone, Debug)]
pub struct TopologyEditor {
    pending: Vec<EdgeSpec>,
    /// The network-wide channel defaults being edited.
    pending_network: NetworkSpec,
    /// The edge whose channel the sliders edit (`None`: all edges).
    channel_edge: Option<usize>,
    /// The chosen edge's down intervals as typed (kept when refused).
    down_text: String,
    /// Why the typed intervals could not be read.
    down_error: Option<String>,
    selected: Option<Node>,
    status: EditStatus,
    new_weight: f64,
    /// Followers with no path from a leader in the pending graph.
    unreachable: Vec<usize>,
    /// The follower whose links the graph highlights (the Learn tour's one-hop step).
    focus: Option<usize>,
}

impl TopologyEditor {
    /// Start from the run's topology.
    pub fn new(run: &Run) -> Self {
        Self {
            pending: run.sim().scenario().edges.clone(),
            pending_network: run.sim().scenario().network.clone(),
            channel_edge: None,
            down_text: String::new(),
            down_error: None,
            selected: None,
            status: EditStatus::Unchanged,
            new_weight: 1.0,
            unreachable: Vec::new(),
            focus: None,
        }
    }

    /// Highlight follower `i`'s links in the graph (`None`: no highlight).
    pub fn set_focus(&mut self, i: Option<usize>) {
        self.focus = i;
    }

    /// Remove every pending edge of follower `i` at once (what removing them one by one in the
    /// list would end in), then try to apply; a follower left with no path from a leader is
    /// refused (Assumption 5) and the simulation keeps its topology.
    pub fn cut_off(&mut self, run: &mut Run, i: usize) -> bool {
        let Some(name) = Self::node_name(run.sim().scenario(), Node::Follower(i)) else {
            return false;
        };
        self.pending.retain(|e| e.from != name && e.to != name);
        self.channel_edge = None;
        self.apply(run)
    }

    /// The edge list being edited.
    pub fn pending(&self) -> &[EdgeSpec] {
        &self.pending
    }

    /// Result of the last edit.
    pub fn status(&self) -> &EditStatus {
        &self.status
    }

    /// Followers no leader reaches in the pending graph.
    pub fn unreachable(&self) -> &[usize] {
        &self.unreachable
    }

    /// Whether the pending list is what the simulation runs.
    pub fn is_applied(&self, run: &Run) -> bool {
        self.pending == run.sim().scenario().edges
            && self.pending_network == run.sim().scenario().network
    }

    fn node_name(s: &Scenario, n: Node) -> Option<String> {
        match n {
            Node::Leader(l) => s.leaders.get(l).map(|x| x.name.clone()),
            Node::Follower(i) => s.followers.get(i).map(|x| x.name.clone()),
        }
    }

    /// Index of the pending edge between two named nodes (either direction).
    pub fn find(&self, a: &str, b: &str) -> Option<usize> {
        self.pending
            .iter()
            .position(|e| (e.from == a && e.to == b) || (e.from == b && e.to == a))
    }

    /// Add the edge a–b if it is missing, remove it if present; then try to apply.
    pub fn toggle(&mut self, run: &mut Run, a: Node, b: Node) -> bool {
        if a == b {
            return false;
        }
        if let (Node::Leader(_), Node::Leader(_)) = (a, b) {
            self.status = EditStatus::Rejected(
                "two leaders cannot be connected: leaders only transmit to followers".into(),
            );
            return false;
        }
        let s = run.sim().scenario();
        let (Some(na), Some(nb)) = (Self::node_name(s, a), Self::node_name(s, b)) else {
            return false;
        };
        match self.find(&na, &nb) {
            Some(k) => {
                self.pending.remove(k);
            }
            None => {
                // Leader edges are written leader first, the way the scenario files write them.
                let (from, to) = if matches!(b, Node::Leader(_)) {
                    (nb, na)
                } else {
                    (na, nb)
                };
                self.pending.push(EdgeSpec {
                    weight: self.new_weight,
                    ..EdgeSpec::new(&from, &to)
                });
            }
        }
        self.apply(run)
    }

    /// Set the weight of pending edge `k`; then try to apply.
    pub fn set_weight(&mut self, run: &mut Run, k: usize, w: f64) -> bool {
        let Some(e) = self.pending.get_mut(k) else {
            return false;
        };
        e.weight = w;
        self.apply(run)
    }

    /// Make follower edge `k` one-way (`from` → `to`) or undirected; then try to apply.
    pub fn set_directed(&mut self, run: &mut Run, k: usize, directed: bool) -> bool {
        let Some(e) = self.pending.get_mut(k) else {
            return false;
        };
        e.directed = directed;
        self.apply(run)
    }

    /// Reverse one-way edge `k`; then try to apply.
    pub fn reverse(&mut self, run: &mut Run, k: usize) -> bool {
        let Some(e) = self.pending.get_mut(k) else {
            return false;
        };
        std::mem::swap(&mut e.from, &mut e.to);
        self.apply(run)
    }

    /// The channel defaults being edited.
    pub fn pending_network(&self) -> &NetworkSpec {
        &self.pending_network
    }

    /// Pick the edge whose channel the sliders edit (`None`: all edges).
    pub fn select_channel(&mut self, edge: Option<usize>) {
        self.channel_edge = edge.filter(|&k| k < self.pending.len());
        self.down_text = self
            .channel_edge
            .and_then(|k| self.pending.get(k))
            .map_or_else(String::new, |e| format_down(&e.down));
        self.down_error = None;
    }

    /// Read `down_text` as edge `k`'s down intervals (`[[t0, t1], …]`, empty: always up) and try
    /// to apply; a text that is not a list of pairs is refused with the reason, and kept.
    pub fn apply_down_text(&mut self, run: &mut Run, k: usize) -> bool {
        let text = self.down_text.trim();
        let parsed = if text.is_empty() {
            Ok(Vec::new())
        } else {
            #[derive(serde::Deserialize)]
            struct Down {
                down: Vec<[f64; 2]>,
            }
            toml::from_str::<Down>(&format!("down = {text}")).map(|d| d.down)
        };
        match parsed {
            Ok(down) => {
                self.down_error = None;
                let Some(e) = self.pending.get_mut(k) else {
                    return false;
                };
                e.down = down;
                self.apply(run)
            }
            Err(_) => {
                self.down_error = Some(format!(
                    "edges[{k}].down: \"{text}\" is not a list of [t0, t1] pairs (write e.g. [[10, 20], [30, 35]], or nothing for always up)"
                ));
                false
            }
        }
    }

    /// Set a channel field of every edge (`None`: the network defaults, clearing each edge's own
    /// value of that field) or of edge `k`; then try to apply.
    pub fn set_channel(&mut self, run: &mut Run, edge: Option<usize>, field: ChannelField) -> bool {
        match edge {
            None => {
                match field {
                    ChannelField::Delay(d) => self.pending_network.delay_secs = d,
                    ChannelField::Loss(p) => self.pending_network.loss_probability = p,
                    ChannelField::Rate(r) => self.pending_network.sample_rate_hz = r,
                }
                for e in &mut self.pending {
                    match field {
                        ChannelField::Delay(_) => e.delay_secs = None,
                        ChannelField::Loss(_) => e.loss_probability = None,
                        ChannelField::Rate(_) => e.sample_rate_hz = None,
                    }
                }
            }
            Some(k) => {
                let Some(e) = self.pending.get_mut(k) else {
                    return false;
                };
                match field {
                    ChannelField::Delay(d) => e.delay_secs = Some(d),
                    ChannelField::Loss(p) => e.loss_probability = Some(p),
                    // An edge cannot unset a network-wide rate by `None`: a rate at or above the
                    // step rate transmits every step.
                    ChannelField::Rate(r) => e.sample_rate_hz = r,
                }
            }
        }
        self.apply(run)
    }

    /// Remove pending edge `k`; then try to apply.
    pub fn remove(&mut self, run: &mut Run, k: usize) -> bool {
        if k >= self.pending.len() {
            return false;
        }
        self.pending.remove(k);
        self.channel_edge = None;
        self.apply(run)
    }

    /// Throw the pending edits away and show the running topology again.
    pub fn revert(&mut self, run: &Run) {
        self.pending = run.sim().scenario().edges.clone();
        self.pending_network = run.sim().scenario().network.clone();
        self.status = EditStatus::Unchanged;
        self.unreachable.clear();
        self.selected = None;
    }

    /// Validate the pending list and, if it is valid, apply it to the running simulation.
    pub fn apply(&mut self, run: &mut Run) -> bool {
        self.unreachable = pending_unreachable(run.sim().scenario(), &self.pending);
        match run
            .sim_mut()
            .set_network(self.pending_network.clone(), self.pending.clone())
        {
            Ok(r) => {
                run.refresh_latest();
                self.status = EditStatus::Applied(r.warnings);
                true
            }
            Err(r) => {
                self.status = EditStatus::Refused(r);
                false
            }
        }
    }
}

/// Followers unreachable from every leader in an edge list (unknown names are ignored).
fn pending_unreachable(s: &Scenario, edges: &[EdgeSpec]) -> Vec<usize> {
    let names = validate::node_names(s);
    let mut r = Report::default();
    let (fa, la) = validate::compile_edge_list(&mut r, edges, &names);
    Topology::from_arcs(s.leaders.len(), s.followers.len(), &fa, &la).unreachable_followers()
}

/// Intervals as the text field shows them, e.g. `[[10, 20], [30, 35]]`.
fn format_down(down: &[[f64; 2]]) -> String {
    if down.is_empty() {
        return String::new();
    }
    let parts: Vec<String> = down.iter().map(|[a, b]| format!("[{a}, {b}]")).collect();
    format!("[{}]", parts.join(", "))
}

/// One channel setting, as the sliders change it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ChannelField {
    /// Delay [s].
    Delay(f64),
    /// Loss probability.
    Loss(f64),
    /// Sampling rate [Hz] (`None`: continuous).
    Rate(Option<f64>),
}

/// Draw the editor. `check` describes the running topology. Returns whether an edit was applied
/// to the running simulation this frame.
pub fn topology_ui(
    ui: &mut egui::Ui,
    run: &mut Run,
    ed: &mut TopologyEditor,
    check: Option<&CheckReport>,
    dark: bool,
) -> bool {
    let (nl, nf) = (run.sim().num_leaders(), run.sim().num_followers());
    let mut changed = false;

    if let Some(a) = run
        .sim()
        .scenario()
        .assumed
        .iter()
        .find(|a| a.to_lowercase().contains("topology"))
    {
        let tag = if a.contains("Fig. 1") {
            "Topology assumed (paper Fig. 1 unavailable)"
        } else {
            "Topology assumed"
        };
        ui.colored_label(theme::verdict(None, dark), format!("● {tag}"))
            .on_hover_text(theme::plain(a));
    }
    if nf <= MAX_DRAWN_GRAPH {
        ui.label(
            RichText::new(
                "Click two nodes to add or remove an edge (a leader and a follower: a leader link). Arrows: one-way; dashed: delayed, lossy, sampled or switching.",
            )
            .small()
            .weak(),
        );
        changed |= graph::graph_view(ui, run, ed, nl, nf);
    } else {
        let t = run.sim().topology();
        let leader_links = t.b().iter().filter(|&&b| b > 0.0).count();
        ui.label(format!(
            "{nf} followers, {nl} leaders, {} edges; {leader_links} followers hear a leader; mean follower degree {:.1}",
            ed.pending.len(),
            2.0 * (ed.pending.len().saturating_sub(leader_links)) as f64 / nf.max(1) as f64
        ));
        ui.label(
            RichText::new(format!(
                "The graph is drawn up to {MAX_DRAWN_GRAPH} followers; edit edges in the list below or in a scenario file."
            ))
            .small()
            .weak(),
        );
    }

    // Status of the last edit.
    let err = theme::error_text(dark);
    match &ed.status {
        EditStatus::Unchanged => {}
        EditStatus::Applied(warnings) => {
            ui.colored_label(
                theme::verdict(Some(true), dark),
                "● Edit applied: Assumption 5 holds",
            );
            for w in warnings {
                ui.colored_label(
                    theme::verdict(None, dark),
                    format!("Warning: {}", theme::plain(&w.message)),
                )
                .on_hover_text(format!("fix: {}", theme::plain(&w.fix)));
            }
        }
        EditStatus::Refused(report) => {
            ui.colored_label(
                err,
                "● Not applied: the simulation keeps its last valid topology",
            );
            for e in &report.errors {
                ui.colored_label(err, theme::plain(&format!("{}: {}", e.field, e.message)));
                ui.label(RichText::new(theme::plain(&format!("fix: {}", e.fix))).small());
            }
        }
        EditStatus::Rejected(text) => {
            ui.colored_label(err, format!("● {text}"));
        }
    }
    let leader_names: std::collections::HashSet<String> = run
        .sim()
        .scenario()
        .leaders
        .iter()
        .map(|l| l.name.clone())
        .collect();
    if !ed.is_applied(run) && ui.button("Revert to the running topology").clicked() {
        ed.revert(run);
    }

    // Weights.
    ui.horizontal(|ui| {
        ui.label("New edge weight");
        ui.add(
            egui::DragValue::new(&mut ed.new_weight)
                .speed(0.01)
                .range(1e-9..=1e9),
        )
        .accessible_name("weight of new edges");
    });
    egui::CollapsingHeader::new(format!("Edges and weights ({})", ed.pending.len()))
        .id_salt("edge_list")
        .default_open(nf <= 12)
        .show(ui, |ui| {
            let mut action: Option<(usize, Option<f64>)> = None;
            let mut edge_action: Option<EdgeAction> = None;
            egui::ScrollArea::vertical()
                .max_height(180.0)
                .id_salt("edge_scroll")
                .show(ui, |ui| {
                    egui::Grid::new("edge_grid")
                        .striped(true)
                        .num_columns(6)
                        .show(ui, |ui| {
                            for (k, e) in ed.pending.iter().enumerate().take(MAX_EDGE_ROWS) {
                                let leader_edge =
                                    leader_names.contains(&e.from) || leader_names.contains(&e.to);
                                let arrow = if leader_edge || e.directed {
                                    "→"
                                } else {
                                    "–"
                                };
                                ui.label(format!("{} {arrow} {}", e.from, e.to));
                                let mut w = e.weight;
                                if ui
                                    .add(egui::DragValue::new(&mut w).speed(0.01).range(1e-9..=1e9))
                                    .accessible_name(format!("weight {} {arrow} {}", e.from, e.to))
                                    .changed()
                                {
                                    action = Some((k, Some(w)));
                                }
                                if ui
                                    .small_button("×")
                                    .accessible_name(format!("remove {} {arrow} {}", e.from, e.to))
                                    .on_hover_text("remove this edge")
                                    .clicked()
                                {
                                    action = Some((k, None));
                                }
                                if leader_edge {
                                    ui.label("");
                                    ui.label("");
                                } else {
                                    let (text, tip) = if e.directed {
                                        (
                                            "one-way",
                                            "information flows from → to only: click for both ways",
                                        )
                                    } else {
                                        ("both ways", "click to make it one-way (from → to)")
                                    };
                                    if ui
                                        .small_button(text)
                                        .accessible_name(format!(
                                            "direction {} {arrow} {}",
                                            e.from, e.to
                                        ))
                                        .on_hover_text(tip)
                                        .clicked()
                                    {
                                        edge_action = Some(EdgeAction::Direction(k, !e.directed));
                                    }
                                    if !e.directed {
                                        ui.label("");
                                    } else if ui
                                        .small_button("⇆")
                                        .accessible_name(format!(
                                            "reverse {} {arrow} {}",
                                            e.from, e.to
                                        ))
                                        .on_hover_text("reverse the direction")
                                        .clicked()
                                    {
                                        edge_action = Some(EdgeAction::Reverse(k));
                                    }
                                }
                                let chosen = ed.channel_edge == Some(k);
                                if ui
                                    .selectable_label(chosen, "channel")
                                    .accessible_name(format!("channel {} {arrow} {}", e.from, e.to))
                                    .on_hover_text(
                                        "edit this edge's delay, loss and sampling below",
                                    )
                                    .clicked()
                                {
                                    edge_action = Some(EdgeAction::Channel((!chosen).then_some(k)));
                                }
                                ui.end_row();
                            }
                        });
                    if ed.pending.len() > MAX_EDGE_ROWS {
                        ui.label(format!("… and {} more", ed.pending.len() - MAX_EDGE_ROWS));
                    }
                });
            match action {
                Some((k, Some(w))) => {
                    changed |= ed.set_weight(run, k, w);
                }
                Some((k, None)) => {
                    changed |= ed.remove(run, k);
                }
                None => {}
            }
            match edge_action {
                Some(EdgeAction::Direction(k, d)) => changed |= ed.set_directed(run, k, d),
                Some(EdgeAction::Reverse(k)) => changed |= ed.reverse(run, k),
                Some(EdgeAction::Channel(k)) => ed.select_channel(k),
                None => {}
            }
        });
    changed |= channels::channel_ui(ui, run, ed);

    // The running topology's spectrum and Lemma 1 weights.
    egui::CollapsingHeader::new("L_B eigenvalues and W (running topology)")
        .id_salt("lb_w")
        .default_open(nf <= 12)
        .show(ui, |ui| {
            spectrum_ui(ui, check, dark);
            let scenario = run.sim().scenario();
            let w = run.sim().equilibrium_weights();
            ui.label(
                "W = −L_B⁻¹ L_L (row i: follower i's weights on the leaders; q_d,i = Σ_l W_il q_l)",
            );
            egui::ScrollArea::horizontal()
                .id_salt("w_scroll")
                .show(ui, |ui| {
                    egui::Grid::new("w_grid").striped(true).show(ui, |ui| {
                        ui.label("");
                        for l in scenario.leaders.iter().take(12) {
                            ui.label(RichText::new(&l.name).strong());
                        }
                        ui.end_row();
                        for (i, f) in scenario
                            .followers
                            .iter()
                            .enumerate()
                            .take(w.nrows().min(20))
                        {
                            ui.colored_label(theme::follower(i), &f.name);
                            for l in 0..w.ncols().min(12) {
                                ui.label(format!("{:.3}", w[(i, l)]));
                            }
                            ui.end_row();
                        }
                    });
                });
            if w.nrows() > 20 {
                ui.label(format!("… {} more rows", w.nrows() - 20));
            }
        });
    changed
}

/// An edit from the edge list's buttons.
enum EdgeAction {
    Direction(usize, bool),
    Reverse(usize),
    Channel(Option<usize>),
}

/// L_B's spectrum (complex for a directed graph) and what Theorem 1 covers.
fn spectrum_ui(ui: &mut egui::Ui, check: Option<&CheckReport>, dark: bool) {
    let Some(c) = check.filter(|c| !c.lb_eigenvalues_complex.is_empty()) else {
        ui.label(
            RichText::new("L_B eigenvalues skipped for large networks (more than 2,000 followers)")
                .weak(),
        );
        return;
    };
    let ev = &c.lb_eigenvalues_complex;
    let shown: Vec<String> = ev
        .iter()
        .take(24)
        .map(|&[re, im]| match im {
            0.0 => format!("{re:.4}"),
            im if im < 0.0 => format!("{re:.4} − {:.4}i", -im),
            im => format!("{re:.4} + {im:.4}i"),
        })
        .collect();
    let more = if ev.len() > 24 {
        format!(" … ({} in all)", ev.len())
    } else {
        String::new()
    };
    ui.label(format!("λ(L_B) = {}{more}", shown.join(", ")));
    let min = c.lb_min_real_part.unwrap_or(f64::NAN);
    let ok = min > 0.0;
    let verdict = match (c.directed, ok) {
        (false, true) => "L_B positive definite".to_owned(),
        (false, false) => "L_B not positive definite".to_owned(),
        (true, true) => format!("L_B not symmetric (directed); smallest real part {min:.4} > 0"),
        (true, false) => format!("L_B not symmetric (directed); smallest real part {min:.4} ≤ 0"),
    };
    ui.colored_label(theme::verdict(Some(ok), dark), verdict);
    let scope = if c.directed {
        theme::verdict(None, dark)
    } else {
        theme::verdict(Some(true), dark)
    };
    ui.colored_label(scope, format!("Theorem 1: {}", c.theorem_scope))
        .on_hover_text("The paper proves containment for undirected follower graphs; the sign term's robustness argument needs a symmetric L_B.");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    fn paper_run() -> Run {
        Run::new(&presets::get("paper-double").expect("preset"), 1 << 20).expect("valid")
    }

    #[test]
    fn toggling_applies_valid_edits_and_holds_back_invalid_ones() {
        // Adding F1–F3 is applied; cutting F5 off is refused with F5 named and the sim unchanged.
        let mut run = paper_run();
        let mut ed = TopologyEditor::new(&run);
        assert!(ed.toggle(&mut run, Node::Follower(0), Node::Follower(2)));
        assert!(
            run.sim()
                .topology()
                .follower_neighbors(0)
                .iter()
                .any(|&(j, _)| j == 2)
        );
        assert!(ed.toggle(&mut run, Node::Follower(3), Node::Follower(4)));
        let before = run.sim().topology().clone();
        assert!(!ed.toggle(&mut run, Node::Follower(4), Node::Follower(0)));
        assert_eq!(run.sim().topology(), &before);
        assert_eq!(ed.unreachable(), &[4]);
        match ed.status() {
            EditStatus::Refused(r) => {
                assert!(r.errors.iter().any(|e| e.message.contains("F5")), "{r}")
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
        assert!(!ed.is_applied(&run));
        // Two leaders cannot be linked.
        assert!(!ed.toggle(&mut run, Node::Leader(0), Node::Leader(1)));
        ed.revert(&run);
        assert!(ed.is_applied(&run));
    }
}
