//! libFuzzer target: any bytes through parse → validate → bounded run → check → CSV → summary;
//! `containment::fuzz::exercise` panics if a NaN or infinity gets through unflagged.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = containment::fuzz::exercise(data);
});
