//! Edits between steps: a follower's law, the edge list and the channel settings replaced
//! without touching the integrated state (what is in flight in the channels stays).

use super::{Scratch, Simulation};
use crate::sim::controller;
use crate::sim::graph::Topology;
use crate::sim::integrator::Rk4;
use crate::sim::laws::{Law, LawSpec};
use crate::sim::layout::StateLayout;
use crate::sim::network::{Channels, NetworkSpec};
use crate::sim::scenario::{EdgeSpec, GainOverride};
use crate::sim::validate::{self, Report};

impl Simulation {
    /// Replace the law of one follower (`Some(i)`) or of all followers (`None`: sets the default
    /// and clears per-follower laws and gain overrides). Takes effect at the next step; q and q̇ are
    /// kept, and so is each follower's internal state while its law keeps the same layout (a
    /// follower switching to a law with a different internal state starts it from zero).
    pub fn set_law(&mut self, follower: Option<usize>, law: LawSpec) -> Result<(), Report> {
        let m = self.sys.dim;
        let mut r = Report::default();
        let field = follower.map_or_else(
            || "controller".to_owned(),
            |i| format!("followers[{i}].controller"),
        );
        let compiled = law.compile(&mut r, &field, m).ok_or_else(|| r.clone())?;
        let mut scenario = self.scenario.clone();
        let mut laws = self.sys.laws.clone();
        match follower {
            Some(i) => {
                let (Some(slot), Some(spec)) = (laws.get_mut(i), scenario.followers.get_mut(i))
                else {
                    let mut r = Report::default();
                    r.error(field, "no such follower", "pick an existing follower");
                    return Err(r);
                };
                *slot = compiled;
                spec.controller = Some(law);
                spec.gains = GainOverride::default();
            }
            None => {
                laws.iter_mut().for_each(|g| *g = compiled.clone());
                scenario.controller = law;
                scenario.followers.iter_mut().for_each(|f| {
                    f.controller = None;
                    f.gains = GainOverride::default();
                });
            }
        }
        let mut r = Report::default();
        validate::check_law_neighbours(&mut r, &scenario, &self.sys.topology, &laws, m);
        if !r.is_valid() {
            return Err(r);
        }
        self.install_laws(laws);
        self.scenario = scenario;
        Ok(())
    }

    /// Swap in new laws, carrying each follower's internal state over where its size is unchanged.
    fn install_laws(&mut self, laws: Vec<Law>) {
        let layout = StateLayout::new(&laws, self.sys.dim)
            .with_actuator_dims(&self.sys.layout.actuator_dims());
        if layout != self.sys.layout {
            let old = std::mem::replace(&mut self.sys.layout, layout);
            let mut x = vec![0.0; self.sys.layout.len()];
            let n = old.qd().end;
            x[..n].copy_from_slice(&self.x[..n]);
            let (_, _, z_old) = old.split(&self.x);
            let z_new = self.sys.layout.z();
            for i in 0..laws.len() {
                let (a, b) = (old.z_of(i), self.sys.layout.z_of(i));
                if a.len() == b.len() {
                    x[z_new.start + b.start..z_new.start + b.end].copy_from_slice(&z_old[a]);
                }
            }
            let (a_old, a_new) = (old.a(), self.sys.layout.a());
            x[a_new].copy_from_slice(&self.x[a_old]);
            self.x = x;
            self.x_stage = vec![0.0; self.sys.layout.len()];
            self.rk4 = Rk4::new(self.sys.layout.len());
        }
        self.sys.laws = laws;
        self.recompile_channels();
    }

    /// Compile the channels for the current graph, laws and channel settings, keeping what is in
    /// flight (the history's frames; receivers hold the current live values).
    fn recompile_channels(&mut self) {
        let m = self.sys.dim;
        let channels = Channels::compile(
            &self.sys.base_topology,
            &self.sys.channel_specs,
            self.dt,
            self.sys.seed,
            m,
            controller::message_stride(&self.sys.laws, m),
        );
        let unchanged = channels == self.sys.channels;
        self.sys.channels = channels;
        self.scratch = Scratch::new(&self.sys);
        if unchanged {
            // A gain or law edit with the same message layout: everything in flight stays as is.
            return;
        }
        let previous = std::mem::take(&mut self.net);
        self.evaluate_instant();
        self.start_channels(Some(&previous));
    }

    /// Replace the edge list. Validated first (unknown nodes, weights, channels, Assumption 5, the
    /// laws' message needs); on error nothing changes and the report says why. The state is kept.
    pub fn set_edges(&mut self, edges: Vec<EdgeSpec>) -> Result<Report, Report> {
        self.set_network(self.scenario.network.clone(), edges)
    }

    /// Replace the network-wide channel defaults and the edge list together (see [`Self::set_edges`]).
    /// What is in flight stays: delayed receivers keep reading the recorded history.
    pub fn set_network(
        &mut self,
        network: NetworkSpec,
        edges: Vec<EdgeSpec>,
    ) -> Result<Report, Report> {
        let names = validate::node_names(&self.scenario);
        let mut r = Report::default();
        let (fa, la) = validate::compile_edge_list(&mut r, &edges, &names);
        let mut candidate = self.scenario.clone();
        candidate.network = network;
        candidate.edges = edges;
        let specs = validate::network::check_channels(&mut r, &candidate);
        let stride = controller::message_stride(&self.sys.laws, self.sys.dim);
        validate::network::check_history_size(&mut r, &candidate, &specs, stride);
        if !r.is_valid() {
            return Err(r);
        }
        let topology = Topology::from_arcs(self.num_leaders(), self.num_followers(), &fa, &la);
        validate::check_assumption5(&mut r, &self.scenario, &topology);
        validate::check_law_neighbours(
            &mut r,
            &self.scenario,
            &topology,
            &self.sys.laws,
            self.sys.dim,
        );
        if !r.is_valid() {
            return Err(r);
        }
        let Some(weights) = validate::check_equilibrium_weights(&mut r, &topology) else {
            return Err(r);
        };
        let schedule = validate::network::schedule_of(&candidate);
        validate::network::check_network_effects(&mut r, &candidate, &topology, &specs, &schedule);
        self.sys.topology = topology.clone();
        self.sys.base_topology = topology;
        self.sys.schedule = schedule;
        self.sys.channel_specs = specs;
        self.weights = weights;
        self.down = vec![false; candidate.edges.len()];
        self.scenario = candidate;
        self.apply_schedule();
        self.recompile_channels();
        self.warnings = r.warnings.clone();
        Ok(r)
    }
}
