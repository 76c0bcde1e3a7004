//! Helpers shared by the xtask integration tests (each test file is its own crate).
#![allow(dead_code)]

use std::{path::PathBuf, process::Output};

/// The shipped example scenes.
pub fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

/// Asserts that a run of the binary succeeded, with its stderr as the message, and returns that
/// stderr (for checks on the progress lines).
#[track_caller]
pub fn assert_success(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{stderr}");
    stderr
}
