//! trajectory.csv written row by row while the run goes on (what `containment run` does) has the
//! bytes of the CSV written from the history afterwards, and a history thinned to fit its budget
//! is noticed (the CLI then writes the file again from the history).

use containment::export::{CsvRows, write_csv};
use containment::sim::{Run, presets};

fn streamed(run: &mut Run, t_end: f64) -> (Vec<u8>, bool) {
    let mut rows = CsvRows::new(run, Vec::new()).expect("header");
    for s in run.recorder().samples() {
        rows.row(s).expect("row");
    }
    let mut fed = Vec::new();
    run.run_to_tapped(t_end, |_| {}, |s| fed.push(s.clone()))
        .expect("run");
    for s in &fed {
        rows.row(s).expect("row");
    }
    let whole = rows.is_history_of(run);
    (rows.finish().expect("flush"), whole)
}

#[test]
fn streamed_rows_equal_the_history_csv() {
    for name in ["paper", "paper-delay"] {
        let s = presets::get(name).expect("preset");
        let mut run = Run::new(&s, 64 << 20).expect("valid");
        let (bytes, whole) = streamed(&mut run, 5.0);
        let mut after = Vec::new();
        write_csv(&run, &mut after).expect("csv");
        assert!(whole, "{name}: every sample was fed");
        assert!(after.len() > 100_000, "{name}: {} bytes", after.len());
        assert!(
            bytes == after,
            "{name}: streamed CSV differs from the history's"
        );
    }
}

#[test]
fn a_thinned_history_is_noticed() {
    let s = presets::get("paper").expect("preset");
    // Room for a few hundred samples: 5 s at the paper's sampling interval outgrows it.
    let mut run = Run::new(&s, 400 << 10).expect("valid");
    let (bytes, whole) = streamed(&mut run, 5.0);
    assert!(run.recorder().stride() > 1, "the history was thinned");
    assert!(!whole, "the stream is not the history any more");
    let mut after = Vec::new();
    write_csv(&run, &mut after).expect("csv");
    assert!(
        after.len() < bytes.len(),
        "the history's CSV has fewer rows"
    );
}
