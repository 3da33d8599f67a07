//! Whole-experiment links: a scenario with every live edit, the time being looked at and the
//! app's view, packed into a URL fragment (`#e=…`) that the web app, the native app and the CLI
//! all open.
//!
//! What travels is the experiment's *recipe*, not its data: a base (a preset's name, a swarm's
//! generator spec, or a whole scenario for a file that has no name to point at) and the
//! `PATH=VALUE` edits ([`crate::sim::overrides`]) that turn the base into the scenario being
//! run. Opening a link rebuilds the base, applies the edits and runs from t = 0 to the stored
//! time, so the state (and its digest) is exactly that of a fresh run of the scenario.
//!
//! The payload is JSON, raw-deflated ([`miniz_oxide`]) and written in unpadded base64url, so a
//! link survives any URL, chat window or slide. A payload that does not decode, inflates past
//! [`MAX_INFLATED_BYTES`], has an unknown version or does not build a scenario is refused with
//! a [`LinkError`] naming the step and the fix; nothing panics.

use crate::sim::overrides::{self, Override};
use crate::sim::presets::{self, SwarmSpec};
use crate::sim::scenario::Scenario;
use base64::Engine as _;
use serde::{Deserialize, Serialize};

/// The payload format this build writes and reads.
pub const VERSION: u32 = 1;
/// The fragment's key: links read `…#e=PAYLOAD`.
pub const FRAGMENT_KEY: &str = "e=";
/// Largest inflated payload accepted [bytes] (a whole 10,000-follower scenario is ~4 MB of JSON).
pub const MAX_INFLATED_BYTES: usize = 32 << 20;
/// Largest link text accepted [characters].
pub const MAX_LINK_CHARS: usize = 8 << 20;

/// What the edits of a link start from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Base {
    /// A built-in preset by name (`containment presets`).
    Preset(String),
    /// A generated swarm: the generator's spec, not its followers.
    Swarm(SwarmSpec),
    /// A whole scenario (from a file, which has no name a fresh browser could look up).
    Scenario(Box<Scenario>),
}

impl Base {
    /// The scenario the base stands for.
    ///
    /// # Errors
    /// An unknown preset, or a swarm spec out of range, with the fix.
    pub fn build(&self) -> Result<Scenario, LinkError> {
        match self {
            Self::Preset(name) => presets::get(name).ok_or_else(|| {
                LinkError::new(
                    format!("the link's base is a preset named \"{name}\", which this build does not have"),
                    format!("open it with a build that has it, or use one of: {}", presets::names().join(", ")),
                )
            }),
            Self::Swarm(spec) => spec.build().map_err(|e| {
                LinkError::new(
                    format!("the link's swarm cannot be generated: {e}"),
                    "make the link again from a valid swarm",
                )
            }),
            Self::Scenario(s) => Ok((**s).clone()),
        }
    }
}

/// One experiment: the scenario as a base plus edits, the time being looked at, and the view.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// Payload format ([`VERSION`]).
    pub v: u32,
    /// What the edits start from.
    pub base: Base,
    /// `PATH=VALUE` edits applied to the base in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
    /// The simulated time being looked at [s]: opening the link runs to it and pauses.
    #[serde(default)]
    pub t: f64,
    /// The app's view (camera, plots, tab), opaque to the core; `None` from the CLI.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view: Option<serde_json::Value>,
}

/// Why a link could not be read, with how to fix it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("link: {message} (fix: {fix})")]
pub struct LinkError {
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub fix: String,
}

impl LinkError {
    fn new(message: impl Into<String>, fix: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            fix: fix.into(),
        }
    }
}

impl Experiment {
    /// `current` as a link from `base`: the edits are the fields where `current` differs from the
    /// base's scenario, or, when the base cannot be built or the edits would not give `current`
    /// back exactly, the whole of `current` as the base.
    pub fn describe(base: Base, current: &Scenario, t: f64) -> Self {
        let set = base
            .build()
            .ok()
            .and_then(|b| overrides::diff(&b, current).map(|set| (b, set)))
            .filter(|(b, set)| apply_texts(b, set).is_ok_and(|s| &s == current))
            .map(|(_, set)| set);
        let (base, set) = match set {
            Some(set) => (base, set),
            None => (Base::Scenario(Box::new(current.clone())), Vec::new()),
        };
        Self {
            v: VERSION,
            base,
            set,
            t,
            view: None,
        }
    }

    /// The scenario the link encodes: the base with the edits applied (not yet validated; a
    /// [`crate::sim::Run`] of it reports what is invalid).
    ///
    /// # Errors
    /// The base cannot be built or an edit does not apply; the message names which.
    pub fn scenario(&self) -> Result<Scenario, LinkError> {
        let base = self.base.build()?;
        apply_texts(&base, &self.set).map_err(|e| {
            LinkError::new(
                format!("an edit of the link does not apply: {e}"),
                "make the link again from a valid scenario",
            )
        })
    }

    /// The fragment (without `#`): `e=PAYLOAD`.
    pub fn to_fragment(&self) -> String {
        // Serialising plain data to JSON cannot fail (no maps with non-string keys, no NaN:
        // serde_json writes non-finite floats as null, which reads back as a refusal).
        let json = serde_json::to_vec(self).unwrap_or_default();
        let deflated = miniz_oxide::deflate::compress_to_vec(&json, 9);
        format!(
            "{FRAGMENT_KEY}{}",
            base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(deflated)
        )
    }

    /// The link: `base_url` (e.g. `https://host/containment/`, or empty for the page-relative
    /// form) followed by `#` and the fragment.
    pub fn to_link(&self, base_url: &str) -> String {
        let base_url = base_url.split('#').next().unwrap_or_default();
        format!("{base_url}#{}", self.to_fragment())
    }

    /// Read a link: a whole URL, a `#e=…` fragment, or the fragment without `#`.
    ///
    /// # Errors
    /// Which step failed (no payload, not base64url, not deflate, too large, not an experiment,
    /// another version, a time that is not a finite non-negative number) and the fix.
    pub fn parse(text: &str) -> Result<Self, LinkError> {
        let text = text.trim();
        if text.len() > MAX_LINK_CHARS {
            return Err(LinkError::new(
                format!(
                    "the link is {} characters long, more than {MAX_LINK_CHARS}",
                    text.len()
                ),
                "copy the link again; it may have been pasted twice",
            ));
        }
        let fragment = text.rsplit_once('#').map_or(text, |(_, f)| f);
        let payload = fragment
            .split('&')
            .find_map(|p| p.strip_prefix(FRAGMENT_KEY))
            .ok_or_else(|| {
                LinkError::new(
                    "it has no experiment (no \"#e=…\" part)",
                    "copy the whole link, including everything after '#'",
                )
            })?;
        if payload.is_empty() {
            return Err(LinkError::new(
                "its \"#e=\" part is empty",
                "copy the whole link, including everything after \"#e=\"",
            ));
        }
        let deflated = base64::engine::general_purpose::URL_SAFE_NO_PAD
            .decode(payload.trim_end_matches('='))
            .map_err(|e| {
                LinkError::new(
                    format!("the experiment is not base64url text ({e})"),
                    "copy the link again; it was cut or changed on the way",
                )
            })?;
        let json =
            miniz_oxide::inflate::decompress_to_vec_with_limit(&deflated, MAX_INFLATED_BYTES)
                .map_err(|e| {
                    let why = match e.status {
                        miniz_oxide::inflate::TINFLStatus::HasMoreOutput => {
                            format!("inflates to more than {} MB", MAX_INFLATED_BYTES >> 20)
                        }
                        _ => "is damaged (not deflate data)".to_owned(),
                    };
                    LinkError::new(
                        format!("the experiment {why}"),
                        "copy the link again; it was cut or changed on the way",
                    )
                })?;
        let version = serde_json::from_slice::<serde_json::Value>(&json)
            .ok()
            .and_then(|v| v.get("v").and_then(serde_json::Value::as_u64));
        if let Some(v) = version.filter(|&v| v != u64::from(VERSION)) {
            return Err(LinkError::new(
                format!("the link was made in format {v}; this build reads format {VERSION}"),
                "open it with the build that made it",
            ));
        }
        let exp: Self = serde_json::from_slice(&json).map_err(|e| {
            LinkError::new(
                format!("the experiment cannot be read: {e}"),
                "copy the link again, or make it with the same version of containment",
            )
        })?;
        if !(exp.t.is_finite() && exp.t >= 0.0) {
            return Err(LinkError::new(
                format!("its time t = {} is not a time", exp.t),
                "make the link again",
            ));
        }
        Ok(exp)
    }
}

/// Whether `text` looks like a link rather than a file name or preset: it has an `e=` fragment.
pub fn looks_like_link(text: &str) -> bool {
    let t = text.trim();
    t.starts_with(FRAGMENT_KEY) || t.contains(&format!("#{FRAGMENT_KEY}"))
}

fn apply_texts(base: &Scenario, set: &[String]) -> Result<Scenario, overrides::OverrideError> {
    let parsed = set
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    overrides::apply(base, &parsed)
}
