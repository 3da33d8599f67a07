//! One grammar for changing a scenario from outside: `PATH=VALUE` over the scenario's own field
//! names, e.g. `controller.gains.alpha1=0.7`, `followers[2].gains.k_s=[100,100,100,1,5,70]`,
//! `controller={kind="pd", gains={k_p=150, k_d=150}}` or `seed=3`.
//!
//! VALUE is a TOML value (a number, `[list]`, `{ inline = "table" }`, `"string"`); a bare word that
//! is not one (`pd`) is taken as a string. The edits are applied to the scenario's own tree and the
//! result is read back exactly like a scenario file, so an unknown field or a value of the wrong
//! type is refused with the path named. Used by `containment run --set`, `compare --variant` and
//! the scenario's `[[variants]]`.

use super::scenario::Scenario;

/// One `PATH=VALUE` edit.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The path as written, e.g. `followers[2].gains.k_s`.
    pub path: String,
    segments: Vec<Segment>,
    value: toml::Value,
}

#[derive(Clone, Debug, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// Why an override could not be read or applied.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("--set {text}: {message} ({fix})")]
pub struct OverrideError {
    /// The override as written.
    pub text: String,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub fix: String,
}

fn err(text: &str, message: impl Into<String>, fix: impl Into<String>) -> OverrideError {
    OverrideError {
        text: text.to_owned(),
        message: message.into(),
        fix: fix.into(),
    }
}

impl Override {
    /// Parse `PATH=VALUE`.
    pub fn parse(text: &str) -> Result<Self, OverrideError> {
        let Some((path, value)) = text.split_once('=') else {
            return Err(err(
                text,
                "has no '='",
                "write PATH=VALUE, e.g. controller.gains.alpha1=0.7",
            ));
        };
        let (path, value) = (path.trim(), value.trim());
        let segments = parse_path(path).ok_or_else(|| {
            err(
                text,
                format!("'{path}' is not a field path"),
                "use field names separated by '.', with [i] for list entries, e.g. followers[2].gains.k_s",
            )
        })?;
        if value.is_empty() {
            return Err(err(
                text,
                "has no value after '='",
                "give a number, a [list], a {table} or a word",
            ));
        }
        Ok(Self {
            path: path.to_owned(),
            segments,
            value: parse_value(value),
        })
    }

    /// Parse a comma-separated list of overrides (commas inside `[…]`, `{…}` or quotes belong to
    /// the value): `controller.gains.alpha1=0.7, seed=3`.
    pub fn parse_list(text: &str) -> Result<Vec<Self>, OverrideError> {
        split_list(text).iter().map(|s| Self::parse(s)).collect()
    }

    fn set(&self, root: &mut toml::Value) -> Result<(), OverrideError> {
        let text = format!("{}={}", self.path, self.value);
        let mut at = root;
        let mut walked = String::new();
        for seg in &self.segments {
            at = match seg {
                Segment::Key(k) => {
                    let Some(table) = at.as_table_mut() else {
                        return Err(err(
                            &text,
                            format!("{walked} is not a table, so it has no field '{k}'"),
                            "check the path against `containment export`",
                        ));
                    };
                    walked = if walked.is_empty() {
                        k.clone()
                    } else {
                        format!("{walked}.{k}")
                    };
                    // A missing key is created: an optional field left out of the file (its
                    // validity is judged when the scenario is read back).
                    table
                        .entry(k.clone())
                        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                }
                Segment::Index(i) => {
                    let Some(list) = at.as_array_mut() else {
                        return Err(err(
                            &text,
                            format!("{walked} is not a list"),
                            "drop the [index]",
                        ));
                    };
                    let len = list.len();
                    walked = format!("{walked}[{i}]");
                    list.get_mut(*i).ok_or_else(|| {
                        err(
                            &text,
                            format!("{walked} is out of range (the list has {len} entries)"),
                            format!("use an index below {len}"),
                        )
                    })?
                }
            };
        }
        *at = self.value.clone();
        Ok(())
    }
}

/// `scenario` with `overrides` applied in order, read back like a scenario file.
pub fn apply(scenario: &Scenario, overrides: &[Override]) -> Result<Scenario, OverrideError> {
    if overrides.is_empty() {
        return Ok(scenario.clone());
    }
    let all = overrides
        .iter()
        .map(|o| format!("{}={}", o.path, o.value))
        .collect::<Vec<_>>()
        .join(", ");
    let mut root = toml::Value::try_from(scenario).map_err(|e| {
        err(
            &all,
            format!("the scenario cannot be edited as a tree: {e}"),
            "edit the scenario file instead",
        )
    })?;
    for o in overrides {
        o.set(&mut root)?;
    }
    root.try_into::<Scenario>().map_err(|e| {
        err(
            &all,
            e.to_string().trim().replace('\n', " "),
            "use a field name and value type of the scenario format (`containment export paper` shows one)",
        )
    })
}

/// The `PATH=VALUE` edits that turn `base` into `target` (each as text, for [`Override::parse`]):
/// one per changed leaf, a whole list when its length changed, a whole table when a field was
/// left out. `None` when only replacing the whole scenario would do (or either cannot be written
/// as a tree). The caller checks the round trip; [`crate::link`] falls back to the whole scenario.
pub fn diff(base: &Scenario, target: &Scenario) -> Option<Vec<String>> {
    let a = toml::Value::try_from(base).ok()?;
    let b = toml::Value::try_from(target).ok()?;
    let mut out = Vec::new();
    diff_into(&mut String::new(), &a, &b, &mut out).then_some(out)
}

/// Push the edits from `a` to `b` at `path`; false if the root itself would need replacing.
fn diff_into(path: &mut String, a: &toml::Value, b: &toml::Value, out: &mut Vec<String>) -> bool {
    use toml::Value::{Array, Table};
    if a == b {
        return true;
    }
    let key_ok = |k: &str| {
        !k.is_empty()
            && k.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    match (a, b) {
        (Table(ta), Table(tb))
            if ta.keys().all(|k| tb.contains_key(k)) && tb.keys().all(|k| key_ok(k)) =>
        {
            for (k, vb) in tb {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                let ok = match ta.get(k) {
                    Some(va) => diff_into(path, va, vb, out),
                    None => {
                        out.push(format!("{path}={vb}"));
                        true
                    }
                };
                path.truncate(len);
                if !ok {
                    return false;
                }
            }
            true
        }
        (Array(xa), Array(xb)) if xa.len() == xb.len() && !path.is_empty() => {
            for (i, (va, vb)) in xa.iter().zip(xb).enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                diff_into(path, va, vb, out);
                path.truncate(len);
            }
            true
        }
        _ if path.is_empty() => false,
        _ => {
            out.push(format!("{path}={b}"));
            true
        }
    }
}

fn parse_path(path: &str) -> Option<Vec<Segment>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        let valid = |s: &str| {
            !s.is_empty()
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        };
        if !valid(name) {
            return None;
        }
        out.push(Segment::Key(name.to_owned()));
        while !rest.is_empty() {
            let close = rest.find(']')?;
            let idx: usize = rest.get(1..close)?.trim().parse().ok()?;
            if !rest.starts_with('[') {
                return None;
            }
            out.push(Segment::Index(idx));
            rest = &rest[close + 1..];
        }
    }
    Some(out)
}

/// A TOML value, or the text as a string when it is not one (`kind=pd`).
fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_owned()))
}

/// The `PATH=VALUE` pieces of a comma-separated list, trimmed, empty ones dropped.
pub fn split_list(text: &str) -> Vec<String> {
    split_top_level(text)
        .into_iter()
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
        .collect()
}

/// Split at commas that are not inside brackets, braces or quotes.
fn split_top_level(text: &str) -> Vec<&str> {
    let (mut depth, mut quote, mut start) = (0i32, None::<char>, 0);
    let mut out = Vec::new();
    for (i, c) in text.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(&text[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&text[start..]);
    out
}
