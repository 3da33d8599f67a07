//! The tour's steps, in order. A step is one entry of [`STEPS`]: its text and a `setup` that
//! uses the app's own actions. The numbers quoted in the texts are what `containment compare`
//! prints for these settings at t = 60 s (dt = 1 ms).

use super::super::view3d::ViewKind;
use super::super::{ContainmentApp, SideTab, plots};
use super::Highlight;
use crate::sim::validate::Report;

/// One step of the tour.
#[derive(Clone, Copy)]
pub struct Step {
    /// Short title.
    pub title: &'static str,
    /// The explanation; paragraphs separated by a blank line.
    pub text: &'static str,
    /// What to look at once it is set up.
    pub look_at: &'static str,
    /// What "Set up" does, in one line.
    pub set_up_hint: &'static str,
    /// Sets the app up: what was done, or why it could not be.
    pub setup: fn(&mut ContainmentApp) -> Result<String, String>,
    /// A tab whose content is shown under the text (Gains or Topology), if any.
    pub panel: Option<SideTab>,
}

/// The follower the one-hop step highlights (F1 in the paper's graph).
pub const FOCUS_FOLLOWER: usize = 0;
/// The follower the Assumption 5 step cuts off (F5: it hears no leader directly).
pub const CUT_OFF_FOLLOWER: usize = 4;
/// α1 = α2 of the "conditions hold" step: just above ½.
pub const ALPHA_MET: f64 = 0.6;
/// α1 of the "below ½" step (α2 stays at [`ALPHA_MET`]).
pub const ALPHA1_BELOW: f64 = 0.3;
/// χ of the "shrink χ" step (χ = 0.001·I; the paper's is diag(50, 50, 50, 0.1, 0.2, 0.2)).
pub const CHI_SMALL: f64 = 1e-3;

/// The tour.
pub const STEPS: &[Step] = &[
    Step {
        title: "The problem: followers and the leaders' hull",
        text: "Five underwater vehicles, the followers F1–F5, must gather inside the region spanned by four moving leaders L1–L4. Each follower is an Euler–Lagrange system M(q)q̈ + C(q, q̇)q̇ + H(q̇) + G(q) + d(t) = τ (eq. 1) whose model and disturbance d are unknown to its controller; it measures only q and q̇.\n\nThe region is the leaders' convex hull: every point Σ_l w_l q_l with weights w_l ≥ 0 that sum to 1. The leaders only transmit. Containment means that every follower's distance to the hull goes to zero (the goal of §3, proved in Theorem 1).",
        look_at: "the 3D view from above (the paper's Fig. 2): grey diamonds are the leaders; the four lie in one inclined plane, so their hull is the shaded rectangle, and it moves along a helix. The coloured bodies are the followers; the rings mark where they will settle (step 2). In the plots, \"distance to the leaders' hull\" falls to zero within about 16 s.",
        set_up_hint: "Loads the paper preset (§6) and turns the 3D view to the top view.",
        setup: |app| {
            app.tour_load("paper")?;
            app.settings.view3d.set_view(ViewKind::Top);
            Ok("the paper's scenario runs from t = 0".into())
        },
        panel: None,
    },
    Step {
        title: "The graph, L_B and Lemma 1's equilibrium points",
        text: "Who hears whom is a graph (§2.1). Here: the ring F1–F2–F3–F4–F5–F1 and the leader links L1→F1 … L4→F4, all weights a_ij = 1 (assumed: the paper's Fig. 1 is missing). From it come the follower Laplacian L_F, B = diag(b_ii) with b_ii = Σ_l a_il, L_B = L_F + B, and L_L, whose entries are −a_il.\n\nAssumption 5 (a path from some leader to every follower) makes L_B invertible. Lemma 1: the weights W = −L_B⁻¹ L_L are ≥ 0 and every row sums to 1, so the point q_d,i = Σ_l W_il q_l lies in the hull. It is where follower i ends up when E1 = 0 (eq. 4): Q_F = −(L_B⁻¹ L_L ⊗ I) Q_L.",
        look_at: "the crosses in the 3D view, one per follower in its colour: the points −L_B⁻¹ L_L q_L (the rings drawn all the time sit on them too). Thin lines join each follower to its point. Below: the graph, and the table W under \"L_B eigenvalues and W\".",
        set_up_hint: "Loads the paper preset and highlights Lemma 1's equilibrium points.",
        setup: |app| {
            app.tour_load("paper")?;
            app.settings.view3d.set_view(ViewKind::Top);
            app.set_highlight(Some(Highlight::Equilibria));
            Ok("equilibrium points highlighted".into())
        },
        panel: Some(SideTab::Topology),
    },
    Step {
        title: "The errors e1 and e2",
        text: "Follower i measures its neighbourhood error e1,i = Σ_j a_ij (q_i − q_j), summed over its follower neighbours and its leaders (eq. 3). Stacked, E1 = (L_B ⊗ I) Q_F + (L_L ⊗ I) Q_L (eq. 4): it is zero exactly when every follower sits on its Lemma 1 point.\n\nThe controller works with the filtered error e2,i = ė1,i + α1,i e1,i (stacked: eq. 5). While e2 is zero, e1 decays like exp(−α1 t), so driving e2 to zero drives e1 to zero. The paper's α1 is 0.2 s⁻¹.",
        look_at: "the plot tab \"e1 and e2\" (log scales). e2 falls first, within a few seconds, then jitters near 10⁻⁵ where the sign term switches each step; e1 then falls along a straight line of slope −α1 (a factor 10 every 11.5 s). Some curves overlap: the graph is symmetric. The tab \"e1 per coordinate\" is the paper's Fig. 4.",
        set_up_hint: "Loads the paper preset and opens the plot tab \"e1 and e2\".",
        setup: |app| {
            app.tour_load("paper")?;
            app.settings.plots.tab = plots::PlotTab::E2;
            Ok("plot tab \"e1 and e2\" open".into())
        },
        panel: None,
    },
    Step {
        title: "The controller, eqs. (8)–(9): one hop of information",
        text: "Follower i applies τ_i = Σ_j a_ij ((k_s,j + I) e2,j − (k_s,i + I) e2,i) − b_ii (k_s,i + I) e2,i + ν_i (eq. 8). Its ν_i integrates the same neighbour differences of (k_s + I) α2 e2 and of the sign terms χ Sgn(e2), with the gain χ (chi) (eq. 9).\n\nSo a follower needs its own e2 and what its direct neighbours send, nothing from further away: one hop. It never uses M, C, H, G or d (model-free). The sign term sits inside ν̇, so τ stays continuous.",
        look_at: "F1's links, highlighted in the 3D view and in the graph below: F1 hears L1, F2 and F5 and no one else. The plot tab \"Effort (Fig. 5)\" shows the τ this produces.",
        set_up_hint: "Loads the paper preset and highlights the links F1 hears.",
        setup: |app| {
            app.tour_load("paper")?;
            app.settings.view3d.set_view(ViewKind::Top);
            app.set_highlight(Some(Highlight::Neighbours(FOCUS_FOLLOWER)));
            Ok("F1's links highlighted".into())
        },
        panel: Some(SideTab::Topology),
    },
    Step {
        title: "Theorem 1's conditions (17)–(18)",
        text: "Theorem 1 proves containment if α1,i > ½ and α2,i > ½ (17), λ_min(χ_i) > ‖Δa,i‖∞ + ‖Δb,i‖∞ / α2,i (18), and k_s is large enough for the initial conditions (a semi-global result). Δa and Δb bound the unknown model and disturbance terms N_d and their derivatives, so (18) cannot be checked from the scenario.\n\nThe conditions are sufficient, not necessary: the paper's own α1 = 0.2, α2 = 0.1 break (17). This step raises both to 0.6, so every condition that can be decided holds.",
        look_at: "Theorem 1's check below: (17) holds for α1 and α2, k_s and χ are positive definite, (18) cannot be decided. The run is contained within about 5 s (the paper's gains: 16 s).",
        set_up_hint: "Loads the paper preset and sets α1 = α2 = 0.6 live.",
        setup: |app| {
            app.tour_load("paper")?;
            app.tour_gains(&[("alpha1", ALPHA_MET), ("alpha2", ALPHA_MET)])?;
            Ok("α1 = α2 = 0.6 for every follower".into())
        },
        panel: Some(SideTab::Gains),
    },
    Step {
        title: "Break Assumption 5: cut a follower off",
        text: "Assumption 5 asks for a path from some leader to every follower. Without it L_B is singular, Lemma 1 gives the cut-off follower no point in the hull, and nothing pulls it there.\n\nThis step asks the graph editor to remove both of F5's links (F4–F5 and F5–F1) in one edit. The editor checks every edit before it reaches the simulation, so it refuses this one and the run keeps its graph.",
        look_at: "the refusal under the graph below: it names Assumption 5 and F5, and F5 is circled in red. The run goes on with the old graph; \"Revert to the running topology\" drops the refused edit.",
        set_up_hint: "Loads the paper preset and tries to remove every link of F5.",
        setup: |app| {
            app.tour_load("paper")?;
            if app.topo.cut_off(&mut app.run, CUT_OFF_FOLLOWER) {
                app.check_dirty = true;
                return Err(
                    "the editor applied the cut: this scenario's F5 still hears a leader".into(),
                );
            }
            match app.topo.status() {
                super::topology::EditStatus::Refused(r) => Ok(format!(
                    "the editor refused the edit, as it must: {}",
                    first_error(r)
                )),
                other => Err(format!("the edit was not tried: {other:?}")),
            }
        },
        panel: Some(SideTab::Topology),
    },
    Step {
        title: "α1 below ½: sufficient, not necessary",
        text: "Now α2 = 0.6 and α1 = 0.3, as if moved with the gain sliders. Condition (17) fails for α1, so Theorem 1 no longer promises anything.\n\nLet it run anyway: the followers still converge into the hull (‖E1‖ about 2·10⁻⁶ at 60 s). (17) is what the proof needs, not what the system needs; the paper's own α1 = 0.2 breaks it too.",
        look_at: "Theorem 1's check below: \"(17) α1 > ½: fails (α1 = 0.300)\". Then the Overview plots: ‖E1‖ keeps falling, and the hull distance reaches zero within about 10 s.",
        set_up_hint: "Loads the paper preset and sets α1 = 0.3, α2 = 0.6 live.",
        setup: |app| {
            app.tour_load("paper")?;
            app.tour_gains(&[("alpha1", ALPHA1_BELOW), ("alpha2", ALPHA_MET)])?;
            Ok("α1 = 0.3, α2 = 0.6 for every follower".into())
        },
        panel: Some(SideTab::Gains),
    },
    Step {
        title: "Shrink χ (chi): the disturbance is no longer rejected",
        text: "The gain χ (chi) scales the sign terms χ Sgn(e2) in ν̇ (eq. 9), the part of the law that cancels the disturbance; (18) asks λ_min(χ) to exceed the disturbance bounds. The disturbance is the paper's d_i = [x' sin 0.5t, 0.5 y' sin 0.25t, 0.2 z' r(t), 0, 0, 0], with x' = dx/dt and r(t) random in [−1, 1] (§6).\n\nThis step sets χ = 0.001·I instead of diag(50, 50, 50, 0.1, 0.2, 0.2), so (18) surely fails. The k_s feedback still keeps the followers close, but the error no longer goes to zero: ‖E1‖ ends near 5·10⁻² instead of 3·10⁻⁵.",
        look_at: "the Overview plots: ‖E1‖ (log scale) levels off instead of falling, and the hull distance stays visibly above zero. Compare with step 1's run.",
        set_up_hint: "Loads the paper preset and sets χ = 0.001·I live.",
        setup: |app| {
            app.tour_load("paper")?;
            app.tour_gains(&[("chi", CHI_SMALL)])?;
            Ok("χ = 0.001·I for every follower".into())
        },
        panel: Some(SideTab::Gains),
    },
    Step {
        title: "Other laws: PD and sliding mode",
        text: "The preset paper-vs-baselines runs four laws side by side on the same seed, start and disturbance (Compare mode): the paper's law (8)–(9); PD, τ = −k_p e1 − k_d ė1; sliding mode, τ = −k_s e2 − β Sgn(e2); and the paper's law with χ ≈ 0.\n\nPD has nothing that cancels the disturbance, so it keeps an error. Sliding mode puts the sign term in τ itself, so τ switches (chatters); the paper's law integrates it and τ stays continuous.",
        look_at: "the Compare plots: at 60 s ‖E1‖ is about 3·10⁻⁵ for the paper's law, 2·10⁻² for PD, 5·10⁻³ for sliding mode and 5·10⁻² for χ ≈ 0. The Compare tab holds the table.",
        set_up_hint: "Loads the preset paper-vs-baselines (four runs in Compare mode).",
        setup: |app| {
            app.tour_load("paper-vs-baselines")?;
            app.settings.plots.tab = plots::PlotTab::Compare;
            Ok(format!(
                "{} runs side by side",
                app.compare.entries().len() + 1
            ))
        },
        panel: None,
    },
    Step {
        title: "Communication delay",
        text: "The paper assumes that messages arrive at once; its conclusion names delays as future work. The preset paper-delay delays every ring link by 50 ms (the leaders' links stay instant) and runs 0, 20, 100 and 300 ms beside it in Compare mode.\n\nA delayed follower acts on its neighbours' old e2. Containment slows, the remaining error grows with the delay, and at 300 ms the followers never settle inside the hull.",
        look_at: "the Compare plots: ‖E1‖ and the hull distance, one colour per delay; the 300 ms run keeps swinging. In the Topology tab the delayed ring links are dashed.",
        set_up_hint: "Loads the preset paper-delay (five delays in Compare mode).",
        setup: |app| {
            app.tour_load("paper-delay")?;
            app.settings.plots.tab = plots::PlotTab::Compare;
            Ok(format!(
                "{} runs side by side",
                app.compare.entries().len() + 1
            ))
        },
        panel: None,
    },
];

/// The first error of a refused edit, as one line.
fn first_error(r: &Report) -> String {
    r.errors
        .first()
        .map_or_else(|| r.to_string(), |e| format!("{}: {}", e.field, e.message))
}
