//! The clickable graph drawing. Nodes sit on one circle, each leader just before the first
//! follower it feeds: with every node on a circle no edge (a chord) can pass through another node,
//! so L2→F2 no longer reads as L2→F1→F2. Undirected edges are plain lines; one-way edges (and
//! every leader link) carry an arrowhead at the receiver; a delayed, lossy, sampled or switching
//! edge is dashed, and faded by its loss probability.

use super::{MAX_LABELLED, MAX_NODE_WIDGETS, Node, TopologyEditor};
use crate::app::theme;
use crate::sim::Run;
use crate::sim::network::NetworkSpec;
use crate::sim::scenario::{EdgeSpec, Scenario};
use crate::sim::validate;
use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};

/// The circle order: each follower in turn, preceded by the leaders whose first follower it is;
/// leaders with no edge at the end.
pub fn circle_order(s: &Scenario, edges: &[EdgeSpec]) -> Vec<Node> {
    let names = validate::node_names(s);
    let (nl, nf) = (s.leaders.len(), s.followers.len());
    let mut first = vec![usize::MAX; nl];
    for e in edges {
        let (a, b) = (names.get(&e.from), names.get(&e.to));
        if let (Some(&(true, l)), Some(&(false, i))) | (Some(&(false, i)), Some(&(true, l))) =
            (a, b)
            && l < nl
        {
            first[l] = first[l].min(i);
        }
    }
    let mut order = Vec::with_capacity(nl + nf);
    for i in 0..nf {
        order.extend((0..nl).filter(|&l| first[l] == i).map(Node::Leader));
        order.push(Node::Follower(i));
    }
    order.extend((0..nl).filter(|&l| first[l] >= nf).map(Node::Leader));
    order
}

/// Screen positions of leaders and followers on one circle in `rect`, in [`circle_order`].
pub fn layout(rect: Rect, s: &Scenario, edges: &[EdgeSpec]) -> (Vec<Pos2>, Vec<Pos2>) {
    let order = circle_order(s, edges);
    let (mut lp, mut fp) = (
        vec![Pos2::ZERO; s.leaders.len()],
        vec![Pos2::ZERO; s.followers.len()],
    );
    let r = (rect.height() * 0.5 - 16.0)
        .min(rect.width() * 0.5 - 16.0)
        .max(10.0);
    let c = rect.center();
    let n = order.len().max(1);
    for (k, node) in order.iter().enumerate() {
        let a = -std::f32::consts::FRAC_PI_2 + std::f32::consts::TAU * k as f32 / n as f32;
        let p = c + r * Vec2::angled(a);
        match *node {
            Node::Leader(l) => lp[l] = p,
            Node::Follower(i) => fp[i] = p,
        }
    }
    (lp, fp)
}

/// Whether an edge's channel (under the defaults `network`) is anything but instant and always up.
pub fn impaired(network: &NetworkSpec, e: &EdgeSpec) -> bool {
    !network.for_edge(e).is_instant() || !e.down.is_empty()
}

/// Draws an arrowhead ending `gap` before `head`, pointing from `tail`.
fn arrowhead(painter: &egui::Painter, tail: Pos2, head: Pos2, gap: f32, colour: Color32) {
    let dir = (head - tail).normalized();
    let tip = head - dir * gap;
    let side = dir.rot90() * 4.0;
    painter.add(egui::Shape::convex_polygon(
        vec![tip, tip - dir * 7.0 + side, tip - dir * 7.0 - side],
        colour,
        Stroke::NONE,
    ));
}

/// The graph; returns whether an edit was applied.
pub fn graph_view(
    ui: &mut egui::Ui,
    run: &mut Run,
    ed: &mut TopologyEditor,
    nl: usize,
    nf: usize,
) -> bool {
    let mut changed = false;
    let scenario = run.sim().scenario().clone();
    let w = ui.available_width().max(120.0);
    let h = (w * 0.85).clamp(160.0, 320.0);
    let (rect, bg) = ui.allocate_exact_size(Vec2::new(w, h), Sense::click());
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals().clone();
    painter.rect_filled(rect, 4.0, visuals.extreme_bg_color);
    let (lp, fp) = layout(rect, &scenario, &ed.pending);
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
    let r_node = if nf <= MAX_LABELLED {
        10.0
    } else {
        (600.0 / nf as f32).clamp(1.5, 6.0)
    };
    for (k, e) in ed.pending.iter().enumerate() {
        let (Some(a), Some(b)) = (pos_of(&e.from), pos_of(&e.to)) else {
            continue;
        };
        let from_leader = names.get(&e.from).is_some_and(|n| n.0);
        let leader_edge = from_leader || names.get(&e.to).is_some_and(|n| n.0);
        let channel = ed.pending_network.for_edge(e);
        let mut colour = if leader_edge {
            theme::LEADER
        } else {
            edge_colour
        };
        colour =
            colour.gamma_multiply((1.0 - 0.75 * channel.loss_probability.clamp(0.0, 1.0)) as f32);
        let mut width = (1.0 + e.weight.clamp(0.1, 5.0) as f32 * 0.6).min(4.0);
        if ed.channel_edge == Some(k) {
            width += 2.0;
        }
        // The Learn tour's focus: the links its follower hears, thick and in the highlight colour.
        if let Some(f) = ed.focus.and_then(|i| scenario.followers.get(i))
            && (e.to == f.name || (e.from == f.name && !e.directed && !from_leader))
        {
            colour = theme::highlight(visuals.dark_mode);
            width += 2.5;
        }
        let stroke = Stroke::new(width, colour);
        if impaired(&ed.pending_network, e) {
            painter.extend(egui::Shape::dashed_line(&[a, b], stroke, 6.0, 4.0));
        } else {
            painter.line_segment([a, b], stroke);
        }
        // Arrowheads at the receiver: leaders transmit, a one-way edge flows from → to.
        if leader_edge {
            let (tail, head) = if from_leader { (a, b) } else { (b, a) };
            arrowhead(&painter, tail, head, r_node + 1.0, colour);
        } else if e.directed {
            arrowhead(&painter, a, b, r_node + 1.0, colour);
        }
        if nf <= MAX_LABELLED && (e.weight != 1.0 || nf <= 12 || channel.delay_secs > 0.0) {
            let mut text = format!("{:.3}", e.weight)
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_owned();
            if channel.delay_secs > 0.0 {
                text += &format!(" · {:.0} ms", channel.delay_secs * 1e3);
            }
            let mid = a + (b - a) * 0.5;
            painter.text(
                mid,
                egui::Align2::CENTER_CENTER,
                text,
                font.clone(),
                visuals.text_color(),
            );
        }
    }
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
        if ed.focus == Some(i) {
            painter.circle_stroke(
                p,
                r_node + 3.0,
                Stroke::new(2.5, theme::highlight(visuals.dark_mode)),
            );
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
            egui::RichText::new(format!(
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

    /// No edge of a preset's graph passes within a node's radius of another node.
    #[test]
    fn no_edge_passes_through_a_node() {
        for name in ["paper", "paper-directed", "demo-2d", "arms", "paper-double"] {
            let s = presets::get(name).unwrap();
            let rect = Rect::from_min_size(Pos2::ZERO, Vec2::new(300.0, 260.0));
            let (lp, fp) = layout(rect, &s, &s.edges);
            let names = validate::node_names(&s);
            let pos = |n: &str| match names[n] {
                (true, l) => lp[l],
                (false, i) => fp[i],
            };
            let all: Vec<(String, Pos2)> = names.keys().map(|n| (n.clone(), pos(n))).collect();
            for e in &s.edges {
                let (a, b) = (pos(&e.from), pos(&e.to));
                for (n, p) in &all {
                    if *n == e.from || *n == e.to {
                        continue;
                    }
                    let ab = b - a;
                    let t = ((*p - a).dot(ab) / ab.length_sq()).clamp(0.0, 1.0);
                    let d = (a + ab * t - *p).length();
                    assert!(
                        d > 14.0,
                        "{name}: edge {}–{} passes {d:.1} px from {n}",
                        e.from,
                        e.to
                    );
                }
            }
        }
    }

    /// The paper graph's circle order puts each leader before the follower it feeds.
    #[test]
    fn leaders_sit_beside_their_followers() {
        let s = presets::paper();
        let order = circle_order(&s, &s.edges);
        let f = Node::Follower;
        let l = Node::Leader;
        assert_eq!(
            order,
            vec![l(0), f(0), l(1), f(1), l(2), f(2), l(3), f(3), f(4)]
        );
    }
}
