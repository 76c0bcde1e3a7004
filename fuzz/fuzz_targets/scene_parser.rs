//! Fuzz target for the scene parser, `xtask::scene::parse` (TOML syntax, the schema of every section, unknown
//! keys). Any UTF-8 text must give either a scene or a typed schema error that names the file; it must never
//! panic. See `fuzz/README.md` for how to run it.
#![no_main]

use std::path::PathBuf;

use libfuzzer_sys::fuzz_target;
use xtask::{error::XtaskError, scene};

const FILE: &str = "fuzz.toml";

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // `parse` only stores the directory (for a later `liquidus_csv` lookup); it touches no file.
    match scene::parse(text, FILE, PathBuf::from("fuzz-scene-dir")) {
        Ok(loaded) => {
            assert_eq!(loaded.file, FILE);
            assert_eq!(loaded.dir, PathBuf::from("fuzz-scene-dir"));
        }
        Err(XtaskError::Schema { file, message }) => {
            assert_eq!(file, FILE);
            assert!(!message.is_empty(), "empty schema message for {text:?}");
        }
        Err(other) => panic!("parse returned a non-schema error {other:?} for {text:?}"),
    }
});
