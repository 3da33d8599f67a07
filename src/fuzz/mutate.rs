//! Seeded mutations of scenario files: byte edits, line splices between corpus files, numeric
//! literals replaced by hazards (NaN, ±inf, 0, −1, 1e308, huge integers …), TOML tables
//! duplicated or removed, and structural edits of the parsed value tree (TOML or JSON).

use rand_core::{RngCore, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Inputs are cut to this size [bytes] so one input stays quick.
pub const MAX_INPUT_BYTES: usize = 64 << 10;

/// Replacement literals for numbers (TOML spelling; JSON gets the ones it can express, plus overflow).
const HAZARDS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "+inf",
    "0",
    "0.0",
    "-0.0",
    "-1",
    "-1.0",
    "1",
    "2",
    "6",
    "7",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e-308",
    "5e-324",
    "1e-12",
    "1e15",
    "1e300",
    "1e400",
    "0.5",
    "85.0",
    "1.5",
    "1.56",
    "-1.56",
    "3.14159",
    "1000000",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775807",
    "-9223372036854775808",
    "99999999999999999999999999999",
];

/// Interesting byte strings to insert.
const TOKENS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    "[[",
    "]]",
    "=",
    ",",
    "\"",
    "'",
    "\n",
    "#",
    ".",
    "-",
    "e",
    "\u{0}",
    "\u{feff}",
    "é",
    "\u{1F980}",
    "\\u0000",
    "\"\"\"",
    "inf",
    "nan",
    "true",
    "[[followers]]\n",
    "[[leaders]]\n",
    "[[edges]]\n",
    "[integration]\n",
];

/// The seeded mutation engine.
pub struct Mutator {
    rng: Pcg64Mcg,
}

impl Mutator {
    /// A mutator whose choices are a function of `seed` only.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: Pcg64Mcg::seed_from_u64(seed),
        }
    }

    /// A uniform integer in `0..n` (0 when n = 0).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            return 0;
        }
        (self.rng.next_u64() % n as u64) as usize
    }

    fn chance(&mut self, one_in: usize) -> bool {
        self.below(one_in) == 0
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> Option<&'a T> {
        let k = self.below(items.len());
        items.get(k)
    }

    /// A new input from `base`, with `other` (another corpus file) available for splicing.
    /// Applies one to three mutations.
    pub fn mutate(&mut self, base: &[u8], other: &[u8]) -> Vec<u8> {
        let mut out = base.to_vec();
        let rounds = 1 + self.below(3);
        for _ in 0..rounds {
            out = match self.below(10) {
                0 => self.byte_edit(out),
                1 => self.splice_lines(&out, other),
                2 | 3 => self.replace_number(&out),
                4 => self.table_edit(&out),
                5..=7 => self.tree_edit(&out),
                8 => self.string_edit(&out),
                _ => self.line_edit(&out),
            };
        }
        out.truncate(MAX_INPUT_BYTES);
        out
    }

    fn byte_edit(&mut self, mut b: Vec<u8>) -> Vec<u8> {
        let n = b.len();
        match self.below(5) {
            0 if n > 0 => {
                let k = self.below(n);
                b[k] ^= 1 << self.below(8);
            }
            1 => {
                let k = self.below(n + 1);
                let tok = self.pick(TOKENS).copied().unwrap_or("=");
                b.splice(k..k, tok.bytes());
            }
            2 if n > 0 => {
                let k = self.below(n);
                let len = 1 + self.below(16.min(n - k));
                b.drain(k..k + len);
            }
            3 if n > 0 => {
                let k = self.below(n);
                let len = 1 + self.below(64.min(n - k));
                let chunk: Vec<u8> = b[k..k + len].to_vec();
                let at = self.below(n + 1);
                b.splice(at..at, chunk);
            }
            _ if n > 0 => {
                let k = self.below(n);
                b[k] = (self.rng.next_u32() & 0xff) as u8;
            }
            _ => b.extend_from_slice(b"name = \"x\"\n"),
        }
        b
    }

    fn lines(b: &[u8]) -> Vec<Vec<u8>> {
        b.split_inclusive(|&c| c == b'\n')
            .map(<[u8]>::to_vec)
            .collect()
    }

    fn line_edit(&mut self, b: &[u8]) -> Vec<u8> {
        let mut lines = Self::lines(b);
        if lines.is_empty() {
            return b.to_vec();
        }
        let k = self.below(lines.len());
        match self.below(3) {
            0 => {
                lines.remove(k);
            }
            1 => {
                let l = lines[k].clone();
                let at = self.below(lines.len() + 1);
                lines.insert(at, l);
            }
            _ => {
                let j = self.below(lines.len());
                lines.swap(k, j);
            }
        }
        lines.concat()
    }

    fn splice_lines(&mut self, b: &[u8], other: &[u8]) -> Vec<u8> {
        let mut lines = Self::lines(b);
        let theirs = Self::lines(other);
        if theirs.is_empty() {
            return b.to_vec();
        }
        let start = self.below(theirs.len());
        let len = 1 + self.below(8.min(theirs.len() - start));
        let chunk = theirs[start..start + len].to_vec();
        let at = self.below(lines.len() + 1);
        if self.chance(2) && at < lines.len() {
            let cut = (at + len).min(lines.len());
            lines.splice(at..cut, chunk);
        } else {
            lines.splice(at..at, chunk);
        }
        lines.concat()
    }

    /// Byte ranges of numeric literals (a digit run with sign, dot, exponent).
    fn numbers(b: &[u8]) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        let mut k = 0;
        while k < b.len() {
            let starts = b[k].is_ascii_digit()
                && (k == 0 || !(b[k - 1].is_ascii_alphanumeric() || b[k - 1] == b'_'));
            if starts {
                let mut s = k;
                if s > 0 && (b[s - 1] == b'-' || b[s - 1] == b'+') {
                    s -= 1;
                }
                let mut e = k;
                while e < b.len()
                    && (b[e].is_ascii_digit()
                        || matches!(b[e], b'.' | b'e' | b'E' | b'_')
                        || (matches!(b[e], b'-' | b'+') && matches!(b[e - 1], b'e' | b'E')))
                {
                    e += 1;
                }
                out.push((s, e));
                k = e;
            } else {
                k += 1;
            }
        }
        out
    }

    fn replace_number(&mut self, b: &[u8]) -> Vec<u8> {
        let nums = Self::numbers(b);
        let Some(&(s, e)) = self.pick(&nums) else {
            return b.to_vec();
        };
        let hazard = self.pick(HAZARDS).copied().unwrap_or("nan");
        let mut out = b.to_vec();
        out.splice(s..e, hazard.bytes());
        // Sometimes hit every number at once (all gains NaN, all weights huge …).
        if self.chance(8) {
            let all = Self::numbers(&out);
            for &(s, e) in all.iter().rev() {
                if self.chance(3) {
                    out.splice(s..e, hazard.bytes());
                }
            }
        }
        out
    }

    fn table_edit(&mut self, b: &[u8]) -> Vec<u8> {
        let lines = Self::lines(b);
        let heads: Vec<usize> = lines
            .iter()
            .enumerate()
            .filter(|(_, l)| l.first() == Some(&b'['))
            .map(|(i, _)| i)
            .collect();
        let Some(&start) = self.pick(&heads) else {
            return b.to_vec();
        };
        let end = heads
            .iter()
            .copied()
            .find(|&h| h > start)
            .unwrap_or(lines.len());
        let block: Vec<Vec<u8>> = lines[start..end].to_vec();
        let mut out = lines;
        match self.below(3) {
            0 => {
                out.drain(start..end);
            }
            1 => {
                let copies = if self.chance(4) {
                    1 + self.below(50)
                } else {
                    1
                };
                let block_bytes: usize = block.iter().map(Vec::len).sum();
                let copies = copies.min(MAX_INPUT_BYTES / block_bytes.max(1)).max(1);
                for _ in 0..copies {
                    out.splice(end..end, block.iter().cloned());
                }
            }
            _ => {
                // Move the table to the end (changes which keys belong to which table).
                out.drain(start..end);
                out.extend(block);
            }
        }
        out.concat()
    }

    fn string_edit(&mut self, b: &[u8]) -> Vec<u8> {
        // Replace a quoted string by another one from the file (duplicate names, self loops) or a
        // unicode / empty name.
        let mut quotes = Vec::new();
        let mut k = 0;
        while k < b.len() {
            if b[k] == b'"'
                && let Some(len) = b[k + 1..].iter().position(|&c| c == b'"' || c == b'\n')
            {
                if b.get(k + 1 + len) == Some(&b'"') {
                    quotes.push((k + 1, k + 1 + len));
                }
                k += len + 2;
                continue;
            }
            k += 1;
        }
        let Some(&(s, e)) = self.pick(&quotes) else {
            return b.to_vec();
        };
        let replacement: Vec<u8> = match self.below(4) {
            0 => Vec::new(),
            1 => "Fø🦀\u{301}".as_bytes().to_vec(),
            _ => match self.pick(&quotes) {
                Some(&(s2, e2)) => b[s2..e2].to_vec(),
                None => Vec::new(),
            },
        };
        let mut out = b.to_vec();
        out.splice(s..e, replacement);
        out
    }

    /// Parse as a TOML or JSON value tree, edit one node, write it back in the same format.
    fn tree_edit(&mut self, b: &[u8]) -> Vec<u8> {
        let Ok(text) = std::str::from_utf8(b) else {
            return b.to_vec();
        };
        let json = text.trim_start().starts_with('{');
        let value: Option<serde_json::Value> = if json {
            serde_json::from_str(text).ok()
        } else {
            toml::from_str::<toml::Value>(text)
                .ok()
                .and_then(|v| serde_json::to_value(v).ok())
        };
        let Some(mut v) = value else {
            return self.byte_edit(b.to_vec());
        };
        let paths = collect_paths(&v);
        let Some(path) = self.pick(&paths).cloned() else {
            return b.to_vec();
        };
        let donor = self
            .pick(&paths)
            .and_then(|p| get(&v, p))
            .cloned()
            .unwrap_or(serde_json::Value::Null);
        let nan_marker = self.edit_node(&mut v, &path, donor);
        if json {
            serde_json::to_string_pretty(&v).map_or_else(|_| b.to_vec(), String::into_bytes)
        } else {
            to_toml(&v, nan_marker).map_or_else(|| b.to_vec(), String::into_bytes)
        }
    }

    /// Edit the node at `path`; returns a non-finite float to write in place of the marker string
    /// (TOML can spell NaN and infinities, JSON values cannot hold them).
    fn edit_node(
        &mut self,
        root: &mut serde_json::Value,
        path: &[Step],
        donor: serde_json::Value,
    ) -> Option<f64> {
        use serde_json::Value;
        let node = get_mut(root, path)?;
        let mut special = None;
        match self.below(9) {
            0 => *node = donor,
            1 => {
                let x = match self.below(6) {
                    0 => f64::NAN,
                    1 => f64::INFINITY,
                    2 => f64::NEG_INFINITY,
                    3 => 1e308,
                    4 => -0.0,
                    _ => 5e-324,
                };
                if x.is_finite() {
                    *node = serde_json::json!(x);
                } else {
                    special = Some(x);
                    *node = Value::String(NONFINITE_MARKER.into());
                }
            }
            2 => *node = serde_json::json!(-1.0),
            3 => *node = serde_json::json!(0),
            4 => {
                // A huge array of one element repeated (capped so the file stays near the size
                // limit: repeating a whole table thousands of times only makes slow inputs).
                let len = [7usize, 100, 2_000][self.below(3)].min(MAX_INPUT_BYTES / size_of(node));
                *node = Value::Array(vec![node.clone(); len.max(1)]);
            }
            5 => {
                // Deep nesting (of small nodes: serialisers are slow on deep trees of big ones).
                let depth = [5usize, 64, 200][self.below(3)];
                let depth = if size_of(node) > 256 {
                    depth.min(8)
                } else {
                    depth
                };
                for _ in 0..depth {
                    *node = Value::Array(vec![node.clone()]);
                }
            }
            6 => match node {
                Value::Array(a) if !a.is_empty() => {
                    let k = self.below(a.len());
                    if self.chance(2) {
                        a.remove(k);
                    } else {
                        let e = a[k].clone();
                        let copies = if self.chance(3) {
                            1 + self.below(200)
                        } else {
                            1
                        };
                        let copies = copies.min(MAX_INPUT_BYTES / size_of(&e)).max(1);
                        for _ in 0..copies {
                            a.push(e.clone());
                        }
                    }
                }
                Value::Object(o) if !o.is_empty() => {
                    let keys: Vec<String> = o.keys().cloned().collect();
                    if let Some(key) = self.pick(&keys) {
                        o.remove(key);
                    }
                }
                _ => *node = Value::Null,
            },
            7 => {
                *node = match node {
                    Value::Number(_) => Value::String("1.0".into()),
                    Value::String(_) => serde_json::json!(1),
                    Value::Array(_) => serde_json::json!({ "kind": "static" }),
                    _ => serde_json::json!([1.0, 2.0]),
                }
            }
            _ => {
                if let Value::Object(o) = node {
                    let key = [
                        "kind", "weight", "q0", "params", "gains", "v", "terms", "typo",
                    ][self.below(8)];
                    o.insert(key.into(), serde_json::json!(1.0));
                } else if let Value::Number(n) = node {
                    let x = n.as_f64().unwrap_or(1.0);
                    *node = serde_json::json!(x * [10.0, -1.0, 1e10, 1e-10][self.below(4)]);
                }
            }
        }
        special
    }
}

/// Serialised size of a node [bytes] (at least 1).
fn size_of(v: &serde_json::Value) -> usize {
    serde_json::to_string(v).map_or(1, |t| t.len().max(1))
}

/// Written into the tree in place of a non-finite float, then replaced in the TOML text.
const NONFINITE_MARKER: &str = "__nonfinite__";

fn to_toml(v: &serde_json::Value, special: Option<f64>) -> Option<String> {
    let t: toml::Value = serde_json::from_value(v.clone()).ok()?;
    let text = toml::to_string(&t).ok()?;
    Some(match special {
        Some(x) => {
            let lit = if x.is_nan() {
                "nan"
            } else if x > 0.0 {
                "inf"
            } else {
                "-inf"
            };
            text.replace(&format!("\"{NONFINITE_MARKER}\""), lit)
        }
        None => text,
    })
}

/// One step of a path into a value tree.
#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

fn collect_paths(v: &serde_json::Value) -> Vec<Vec<Step>> {
    let mut out = Vec::new();
    let mut stack = vec![(v, Vec::new())];
    while let Some((node, path)) = stack.pop() {
        if out.len() > 5_000 {
            break;
        }
        match node {
            serde_json::Value::Object(o) => {
                for (k, child) in o {
                    let mut p = path.clone();
                    p.push(Step::Key(k.clone()));
                    stack.push((child, p));
                }
            }
            serde_json::Value::Array(a) => {
                for (i, child) in a.iter().enumerate().take(64) {
                    let mut p = path.clone();
                    p.push(Step::Index(i));
                    stack.push((child, p));
                }
            }
            _ => {}
        }
        out.push(path);
    }
    out
}

fn get<'a>(v: &'a serde_json::Value, path: &[Step]) -> Option<&'a serde_json::Value> {
    path.iter().try_fold(v, |node, step| match step {
        Step::Key(k) => node.get(k),
        Step::Index(i) => node.get(i),
    })
}

fn get_mut<'a>(v: &'a mut serde_json::Value, path: &[Step]) -> Option<&'a mut serde_json::Value> {
    path.iter().try_fold(v, |node, step| match step {
        Step::Key(k) => node.get_mut(k),
        Step::Index(i) => node.get_mut(i),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same seed gives the same mutations, and inputs never exceed the size cap.
    #[test]
    fn mutations_are_seeded_and_bounded() {
        let base = crate::sim::presets::paper().to_toml().into_bytes();
        let other = crate::sim::presets::demo_2d().to_json().into_bytes();
        let run = |seed| {
            let mut m = Mutator::new(seed);
            (0..200)
                .map(|_| m.mutate(&base, &other))
                .collect::<Vec<_>>()
        };
        let a = run(7);
        assert_eq!(a, run(7));
        assert_ne!(a, run(8));
        assert!(a.iter().all(|x| x.len() <= MAX_INPUT_BYTES));
        assert!(a.iter().any(|x| x != &base), "something changed");
    }

    /// Numeric literals are found with their sign and exponent.
    #[test]
    fn numbers_are_found_whole() {
        let text = b"a = -1.5e-3\nb = [2, 30]\nname = \"F1\"";
        let spans: Vec<&[u8]> = Mutator::numbers(text)
            .into_iter()
            .map(|(s, e)| &text[s..e])
            .collect();
        assert_eq!(spans, vec![&b"-1.5e-3"[..], b"2", b"30"]);
    }
}
