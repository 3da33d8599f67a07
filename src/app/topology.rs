//! The live graph editor. The user edits a *pending* edge list; every edit is validated by
//! `Simulation::set_edges` (names, weights, Assumption 5). A valid list is applied at once (the
//! equilibrium rings move); an invalid one stays pending, is shown with the unreachable followers
//! named, and the running simulation keeps the last valid topology.

use super::theme;
use crate::sim::graph::Topology;
use crate::sim::scenario::EdgeSpec;
use crate::sim::validate::{self, Issue, Report};
use crate::sim::{Run, Scenario};
use egui::{Color32, Pos2, Rect, RichText, Sense, Stroke, Vec2};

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
    selected: Option<Node>,
    status: EditStatus,
    new_weight: f64,
    /// Followers with no path from a leader in the pending graph.
    unreachable: Vec<usize>,
}

impl TopologyEditor {
    /// Start from the run's topology.
    pub fn new(run: &Run) -> Self {
        Self {
            pending: run.sim().scenario().edges.clone(),
            selected: None,
            status: EditStatus::Unchanged,
            new_weight: 1.0,
            unreachable: Vec::new(),
        }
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
                    from,
                    to,
                    weight: self.new_weight,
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

    /// Remove pending edge `k`; then try to apply.
    pub fn remove(&mut self, run: &mut Run, k: usize) -> bool {
        if k >= self.pending.len() {
            return false;
        }
        self.pending.remove(k);
        self.apply(run)
    }

    /// Throw the pending edits away and show the running topology again.
    pub fn revert(&mut self, run: &Run) {
        self.pending = run.sim().scenario().edges.clone();
        self.status = EditStatus::Unchanged;
        self.unreachable.clear();
        self.selected = None;
    }

    /// Validate the pending list and, if it is valid, apply it to the running simulation.
    pub fn apply(&mut self, run: &mut Run) -> bool {
        self.unreachable = pending_unreachable(run.sim().scenario(), &self.pending);
        match run.sim_mut().set_edges(self.pending.clone()) {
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
    let (fe, le) = validate::compile_edge_list(&mut r, edges, &names);
    Topology::new(s.leaders.len(), s.followers.len(), &fe, &le).unreachable_followers()
}

/// Screen positions: leaders in a row on top, followers on a circle below.
fn layout(rect: Rect, nl: usize, nf: usize) -> (Vec<Pos2>, Vec<Pos2>) {
    let top = rect.top() + 22.0;
    let leaders = (0..nl)
        .map(|l| {
            Pos2::new(
                rect.left() + rect.width() * (l as f32 + 0.5) / nl.max(1) as f32,
                top,
            )
        })
        .collect();
    let r = ((rect.height() - 70.0) * 0.5)
        .min(rect.width() * 0.5 - 24.0)
        .max(10.0);
    let c = Pos2::new(rect.center().x, top + 34.0 + r);
    let followers = (0..nf)
        .map(|i| {
            let a =
                -std::f32::consts::FRAC_PI_2 + std::f32::consts::TAU * i as f32 / nf.max(1) as f32;
            c + r * Vec2::angled(a)
        })
        .collect();
    (leaders, followers)
}

/// Draw the editor. `lb_eigenvalues` describe the running topology. Returns whether an edit
/// was applied to the running simulation this frame.
pub fn topology_ui(
    ui: &mut egui::Ui,
    run: &mut Run,
    ed: &mut TopologyEditor,
    lb_eigenvalues: Option<&[f64]>,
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
                "Click two nodes to add or remove an edge (a leader and a follower: a leader link).",
            )
            .small()
            .weak(),
        );
        changed |= graph_view(ui, run, ed, nl, nf);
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
            egui::ScrollArea::vertical()
                .max_height(180.0)
                .id_salt("edge_scroll")
                .show(ui, |ui| {
                    egui::Grid::new("edge_grid")
                        .striped(true)
                        .num_columns(3)
                        .show(ui, |ui| {
                            for (k, e) in ed.pending.iter().enumerate().take(MAX_EDGE_ROWS) {
                                let arrow = if leader_names.contains(&e.from) {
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
        });

    // The running topology's spectrum and Lemma 1 weights.
    egui::CollapsingHeader::new("L_B eigenvalues and W (running topology)")
        .id_salt("lb_w")
        .default_open(nf <= 12)
        .show(ui, |ui| {
            match lb_eigenvalues {
                Some(ev) if !ev.is_empty() => {
                    let shown: Vec<String> =
                        ev.iter().take(24).map(|v| format!("{v:.4}")).collect();
                    let more = if ev.len() > 24 {
                        format!(" … ({} in all)", ev.len())
                    } else {
                        String::new()
                    };
                    let pd = ev.iter().all(|v| *v > 0.0);
                    ui.label(format!("λ(L_B) = {}{more}", shown.join(", ")));
                    ui.colored_label(
                        theme::verdict(Some(pd), dark),
                        if pd {
                            "L_B positive definite"
                        } else {
                            "L_B not positive definite"
                        },
                    );
                }
                _ => {
                    ui.label(
                        RichText::new(
                            "L_B eigenvalues skipped for large networks (more than 500 followers)",
                        )
                        .weak(),
                    );
                }
            }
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

/// The clickable graph drawing (small and medium networks). Returns whether an edit was applied.
fn graph_view(
    ui: &mut egui::Ui,
    run: &mut Run,
    ed: &mut TopologyEditor,
    nl: usize,
    nf: usize,
) -> bool {
    let mut changed = false;
    let scenario = run.sim().scenario().clone();
    // The graph.
    let w = ui.available_width().max(120.0);
    let h = (w * 0.85).clamp(160.0, 320.0);
    let (rect, bg) = ui.allocate_exact_size(Vec2::new(w, h), Sense::click());
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals().clone();
    painter.rect_filled(rect, 4.0, visuals.extreme_bg_color);
    let (lp, fp) = layout(rect, nl, nf);
    let names = validate::node_names(&scenario);
    let pos_of = |name: &str| -> Option<Pos2> {
        match names.get(name) {
            Some(&(true, l)) => lp.get(l).copied(),
            Some(&(false, i)) => fp.get(i).copied(),
            None => None,
        }
    };
    let edge_colour = visuals
        .widgets
        .noninteractive
        .fg_stroke
        .color
        .gamma_multiply(0.6);
    let font = egui::FontId::proportional(11.0);
    for e in &ed.pending {
        let (Some(a), Some(b)) = (pos_of(&e.from), pos_of(&e.to)) else {
            continue;
        };
        let leader_edge =
            names.get(&e.from).is_some_and(|n| n.0) || names.get(&e.to).is_some_and(|n| n.0);
        let stroke = Stroke::new(
            (1.0 + e.weight.clamp(0.1, 5.0) as f32 * 0.6).min(4.0),
            if leader_edge {
                theme::LEADER
            } else {
                edge_colour
            },
        );
        painter.line_segment([a, b], stroke);
        if leader_edge {
            // Arrow head at the follower end: leaders transmit.
            let (tail, head) = if names.get(&e.from).is_some_and(|n| n.0) {
                (a, b)
            } else {
                (b, a)
            };
            let dir = (head - tail).normalized();
            let tip = head - dir * 9.0;
            let side = dir.rot90() * 4.0;
            painter.add(egui::Shape::convex_polygon(
                vec![tip, tip - dir * 7.0 + side, tip - dir * 7.0 - side],
                theme::LEADER,
                Stroke::NONE,
            ));
        }
        if nf <= MAX_LABELLED && (e.weight != 1.0 || nf <= 12) {
            let mid = a + (b - a) * 0.5;
            painter.text(
                mid,
                egui::Align2::CENTER_CENTER,
                format!("{:.3}", e.weight)
                    .trim_end_matches('0')
                    .trim_end_matches('.'),
                font.clone(),
                visuals.text_color(),
            );
        }
    }
    let r_node = if nf <= MAX_LABELLED {
        10.0
    } else {
        (600.0 / nf as f32).clamp(1.5, 6.0)
    };
    let mut clicked: Option<Node> = None;
    let total_nodes = nl + nf;
    let selected = ed.selected;
    let ring = |n: Node, p: Pos2| {
        if selected == Some(n) {
            painter.circle_stroke(
                p,
                r_node + 4.0,
                Stroke::new(2.5, visuals.selection.stroke.color),
            );
        }
    };
    for (l, &p) in lp.iter().enumerate() {
        let n = Node::Leader(l);
        painter.rect_filled(
            Rect::from_center_size(p, Vec2::splat(2.0 * r_node)),
            2.0,
            theme::LEADER,
        );
        ring(n, p);
        if nl <= MAX_LABELLED {
            painter.text(
                p,
                egui::Align2::CENTER_CENTER,
                &scenario.leaders[l].name,
                font.clone(),
                Color32::WHITE,
            );
        }
    }
    for (i, &p) in fp.iter().enumerate() {
        let n = Node::Follower(i);
        painter.circle_filled(p, r_node, theme::follower(i));
        if ed.unreachable.contains(&i) {
            painter.circle_stroke(p, r_node + 2.0, Stroke::new(2.5, theme::BAD));
        }
        ring(n, p);
        if nf <= MAX_LABELLED {
            painter.text(
                p,
                egui::Align2::CENTER_CENTER,
                &scenario.followers[i].name,
                font.clone(),
                Color32::WHITE,
            );
        }
    }
    if total_nodes <= MAX_NODE_WIDGETS {
        let nodes = lp
            .iter()
            .enumerate()
            .map(|(l, &p)| (Node::Leader(l), p, &scenario.leaders[l].name));
        let nodes = nodes.chain(
            fp.iter()
                .enumerate()
                .map(|(i, &p)| (Node::Follower(i), p, &scenario.followers[i].name)),
        );
        for (n, p, name) in nodes {
            let resp = ui.interact(
                Rect::from_center_size(p, Vec2::splat(2.0 * r_node + 6.0)),
                ui.scope_id().with(("graph_node", name)),
                Sense::click(),
            );
            resp.widget_info(|| {
                egui::WidgetInfo::labeled(egui::Role::Button, true, format!("graph node {name}"))
            });
            if resp.clicked() {
                clicked = Some(n);
            }
            resp.on_hover_text(name.as_str());
        }
    } else if bg.clicked()
        && let Some(pos) = bg.interact_pointer_pos()
    {
        let near = |q: Pos2| (q - pos).length() <= r_node + 4.0;
        clicked = lp
            .iter()
            .position(|&q| near(q))
            .map(Node::Leader)
            .or_else(|| fp.iter().position(|&q| near(q)).map(Node::Follower));
    }
    if let Some(n) = clicked {
        // The graph above was drawn before this click: draw it again with the edit.
        ui.ctx().request_repaint();
        match ed.selected {
            None => ed.selected = Some(n),
            Some(s) if s == n => ed.selected = None,
            Some(s) => {
                changed = ed.toggle(run, s, n);
                ed.selected = None;
            }
        }
    }
    if let Some(s) = ed.selected
        && let Some(name) = TopologyEditor::node_name(&scenario, s)
    {
        ui.label(
            RichText::new(format!(
                "{name} selected: click another node to connect or disconnect it"
            ))
            .small(),
        );
    }

    changed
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
