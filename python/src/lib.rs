//! `containment._core`: the simulation core for Python. [`PyScenario`] wraps a scenario (preset,
//! file or TOML text, edited with the `PATH=VALUE` grammar of `containment run --set`); `run`
//! returns the recorded history as numpy arrays and the CLI's summary as a dict; `check` returns
//! the check report; `sweep` runs a sweep file and returns its columns as arrays. Every error is a
//! `ValueError` naming the field and the fix; nothing here panics on bad input. Runs and sweeps
//! let go of the GIL and stop on Ctrl-C with `KeyboardInterrupt` ([`interrupt`]).

mod interrupt;

use containment::sim::overrides::{self, Override};
use containment::sim::{Run, Scenario, check, presets};
use containment::sweep::{self, METRICS, Plan, SweepSpec};
use containment::{digest, export};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A scenario: leaders, followers, graph, law, disturbance and integration settings.
#[pyclass(name = "Scenario", module = "containment", frozen)]
#[derive(Clone)]
struct PyScenario {
    inner: Scenario,
}

#[pymethods]
impl PyScenario {
    /// A built-in preset by name (see `presets()`).
    #[staticmethod]
    fn from_preset(name: &str) -> PyResult<Self> {
        presets::get(name)
            .map(|inner| Self { inner })
            .ok_or_else(|| {
                value_error(format!(
                    "no preset named {name:?}; presets: {}",
                    presets::names().join(", ")
                ))
            })
    }

    /// A scenario file (.toml or .json).
    #[staticmethod]
    fn from_file(path: &str) -> PyResult<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| value_error(format!("reading {path}: {e}")))?;
        Self::from_toml(&text).map_err(|e| value_error(format!("{path}: {e}")))
    }

    /// Scenario text (TOML, or JSON starting with `{`).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Scenario::parse(text)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    /// The scenario as TOML (what `containment export` prints).
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// A copy with `PATH=VALUE` edits applied, e.g. `s.with_set(["controller.gains.alpha1=0.7"])`.
    fn with_set(&self, edits: Vec<String>) -> PyResult<Self> {
        apply(&self.inner, &edits).map(|inner| Self { inner })
    }

    /// Its name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// Number of followers.
    #[getter]
    fn num_followers(&self) -> usize {
        self.inner.followers.len()
    }

    /// Configuration dimension m.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}: {} leaders, {} followers, m = {})",
            self.inner.name,
            self.inner.leaders.len(),
            self.inner.followers.len(),
            self.inner.dim
        )
    }
}

fn apply(s: &Scenario, edits: &[String]) -> PyResult<Scenario> {
    let edits = edits
        .iter()
        .map(|e| Override::parse(e))
        .collect::<Result<Vec<_>, _>>()
        .map_err(value_error)?;
    overrides::apply(s, &edits).map_err(value_error)
}

/// The built-in presets' names.
#[pyfunction]
fn presets_list() -> Vec<&'static str> {
    presets::names()
}

fn json_to_py<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(value_error)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Run `scenario` to `t_end` (its own horizon if None) after the `set` edits. Returns a dict:
/// `t` (N,), `q`, `qd`, `e1`, `equilibrium_q`, `tau` (N, F, m), `leader_q` (N, L, m),
/// `hull_distance`, `hull_distance_position`, `force_norm`, `moment_norm` (N, F), `e1_norm`
/// (N,), and `summary` (the CLI's summary.json as a dict). A run that diverges still returns
/// what it recorded, with `summary["completed"] == False` and `summary["error"]`.
#[pyfunction]
#[pyo3(signature = (scenario, t_end = None, set = None))]
fn run<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    t_end: Option<f64>,
    set: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut s = apply(&scenario.inner, &set.unwrap_or_default())?;
    if let Some(t) = t_end {
        if !(t.is_finite() && t > 0.0) {
            return Err(value_error(format!(
                "t_end = {t}: give a positive, finite horizon in seconds"
            )));
        }
        s.integration.t_end_secs = t;
    }
    let mut r = Run::new(&s, containment::sim::run::DEFAULT_HISTORY_BYTES)
        .map_err(|report| value_error(format!("the scenario is invalid:\n{report}")))?;
    // Interruptible and without the GIL; the samples are finished on a second thread, as
    // `containment run` does (the same history as on one).
    let t_end = s.integration.t_end_secs;
    let (result, wall) = interrupt::interruptible(py, |cancel| {
        let start = std::time::Instant::now();
        let result = r.run_to_pipelined_unless(t_end, cancel, |_| {}, |_| {});
        (result, start.elapsed().as_secs_f64())
    })?;
    let summary = export::summary(&r, wall, result.err().map(|e| e.to_string()));
    history(py, &r, &summary)
}

fn history<'py>(
    py: Python<'py>,
    r: &Run,
    summary: &export::RunSummary,
) -> PyResult<Bound<'py, PyDict>> {
    let sim = r.sim();
    let (nf, nl, m) = (sim.num_followers(), sim.num_leaders(), sim.dim());
    let samples = r.recorder().samples();
    let n = samples.len();
    let per = |f: &dyn Fn(&containment::sim::metrics::Sample) -> &[f64], width: usize| {
        let mut v = Vec::with_capacity(n * width);
        for s in samples {
            let x = f(s);
            v.extend((0..width).map(|k| x.get(k).copied().unwrap_or(f64::NAN)));
        }
        v
    };
    let cube = |v: Vec<f64>, rows: usize| -> PyResult<_> {
        Array3::from_shape_vec((n, rows, m), v)
            .map(|a| a.into_pyarray(py))
            .map_err(value_error)
    };
    let square = |v: Vec<f64>| -> PyResult<_> {
        Array2::from_shape_vec((n, nf), v)
            .map(|a| a.into_pyarray(py))
            .map_err(value_error)
    };
    let d = PyDict::new(py);
    d.set_item(
        "t",
        PyArray1::from_vec(py, samples.iter().map(|s| s.t_secs).collect()),
    )?;
    d.set_item("q", cube(per(&|s| &s.snapshot.x[..nf * m], nf * m), nf)?)?;
    d.set_item(
        "qd",
        cube(per(&|s| &s.snapshot.x[nf * m..2 * nf * m], nf * m), nf)?,
    )?;
    d.set_item("e1", cube(per(&|s| &s.e1, nf * m), nf)?)?;
    d.set_item(
        "equilibrium_q",
        cube(per(&|s| &s.equilibrium_q, nf * m), nf)?,
    )?;
    d.set_item("tau", cube(per(&|s| &s.tau, nf * m), nf)?)?;
    d.set_item("leader_q", cube(per(&|s| &s.leader_q, nl * m), nl)?)?;
    d.set_item(
        "hull_distance",
        square(per(&|s| &s.hull_distance_configuration, nf))?,
    )?;
    d.set_item(
        "hull_distance_position",
        square(per(&|s| &s.hull_distance_position, nf))?,
    )?;
    d.set_item("force_norm", square(per(&|s| &s.force_norm, nf))?)?;
    d.set_item("moment_norm", square(per(&|s| &s.moment_norm, nf))?)?;
    d.set_item(
        "e1_norm",
        PyArray1::from_vec(py, samples.iter().map(|s| s.e1_norm).collect()),
    )?;
    d.set_item("summary", json_to_py(py, summary)?)?;
    Ok(d)
}

/// `containment check`'s report as a dict (valid, errors, warnings, L_B's eigenvalues, Lemma 1's
/// weights, the law's conditions, the paper's assumptions).
#[pyfunction]
fn check_scenario<'py>(py: Python<'py>, scenario: &PyScenario) -> PyResult<Bound<'py, PyAny>> {
    json_to_py(py, &check::check(&scenario.inner))
}

/// The FNV-1a state digest of `scenario` run to its horizon, as `containment run` reports it.
#[pyfunction]
fn run_digest(py: Python<'_>, scenario: &PyScenario) -> PyResult<String> {
    let s = &scenario.inner;
    let mut r =
        Run::new(s, 1 << 20).map_err(|report| value_error(format!("invalid:\n{report}")))?;
    let t_end = s.integration.t_end_secs;
    let _ = interrupt::interruptible(py, |cancel| {
        r.run_to_pipelined_unless(t_end, cancel, |_| {}, |_| {})
    })?;
    Ok(digest::hex(digest::state_digest(r.sim().state())))
}

/// A sweep: the sweep file's text (TOML) and the directory its `base` file path is relative to.
/// Returns `(columns, runs)`: `columns` maps each axis path and `seed`, each metric, `completed`,
/// `error` and `state_digest` to a list or numpy array with one entry per run, in run order;
/// `runs` selects a subset of run indices (all if None), which is how a cluster backend splits it;
/// they run on `threads` threads (all cores if None; a cluster's worker asks for 1), without the
/// GIL.
#[pyfunction]
#[pyo3(signature = (text, base_dir = ".", runs = None, threads = None))]
fn sweep_text<'py>(
    py: Python<'py>,
    text: &str,
    base_dir: &str,
    runs: Option<Vec<usize>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    if threads == Some(0) {
        return Err(value_error(
            "threads = 0: give at least 1, or None for all cores",
        ));
    }
    let spec = SweepSpec::parse(text).map_err(value_error)?;
    let base = match presets::get(&spec.base) {
        Some(s) => s,
        None => {
            let path = std::path::Path::new(base_dir).join(&spec.base);
            let t = std::fs::read_to_string(&path).map_err(|e| {
                value_error(format!(
                    "base = {:?}: neither a preset nor a readable file ({}: {e})",
                    spec.base,
                    path.display()
                ))
            })?;
            Scenario::parse(&t).map_err(|e| value_error(format!("{}: {e}", path.display())))?
        }
    };
    let plan = Plan::new(&spec, &base).map_err(value_error)?;
    let runs: Vec<usize> = match runs {
        Some(r) => {
            if let Some(&bad) = r.iter().find(|&&k| k >= plan.len()) {
                return Err(value_error(format!(
                    "run {bad} is out of range: the sweep has {} runs",
                    plan.len()
                )));
            }
            r
        }
        None => (0..plan.len()).collect(),
    };
    let rows: Vec<sweep::Row> = interrupt::interruptible(py, |cancel| {
        sweep::map_runs(&runs, threads, |k| sweep::run_unless(&plan, k, cancel))
    })?
    .into_iter()
    .flatten()
    .collect();
    let d = PyDict::new(py);
    d.set_item(
        "run",
        PyArray1::from_vec(py, rows.iter().map(|r| r.run as u64).collect()),
    )?;
    for (a, path) in plan.paths.iter().enumerate() {
        let col: Vec<String> = rows.iter().map(|r| r.values[a].clone()).collect();
        d.set_item(path, PyList::new(py, col)?)?;
    }
    d.set_item(
        "seed",
        PyArray1::from_vec(py, rows.iter().map(|r| r.seed).collect()),
    )?;
    for (k, metric) in METRICS.iter().enumerate() {
        d.set_item(
            *metric,
            PyArray1::from_vec(py, rows.iter().map(|r| r.metrics[k]).collect()),
        )?;
    }
    d.set_item(
        "completed",
        PyList::new(py, rows.iter().map(|r| r.completed))?,
    )?;
    d.set_item(
        "error",
        PyList::new(py, rows.iter().map(|r| r.error.clone().unwrap_or_default()))?,
    )?;
    d.set_item(
        "state_digest",
        PyList::new(py, rows.iter().map(|r| r.state_digest.clone()))?,
    )?;
    d.set_item("num_runs", plan.len())?;
    Ok(d)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_function(wrap_pyfunction!(presets_list, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(run_digest, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_text, m)?)?;
    Ok(())
}
