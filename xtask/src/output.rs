//! Output files: written to a temporary name in the same folder and renamed into place, so an interrupted run
//! never leaves a truncated file.

use std::{
    io::Write,
    path::{Path, PathBuf},
};

use crate::error::XtaskError;

/// Creates `dir` if needed and checks that a file can be written there, before any computation starts.
pub fn prepare_dir(dir: &Path) -> Result<(), XtaskError> {
    let io = |e: std::io::Error, what: &str| XtaskError::Io {
        path: dir.display().to_string(),
        message: format!("output folder cannot be used ({what}): {e}"),
    };
    std::fs::create_dir_all(dir).map_err(|e| io(e, "cannot create it"))?;
    let probe = dir.join(format!(".write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| io(e, "cannot write to it"))?;
    std::fs::remove_file(&probe).map_err(|e| io(e, "cannot remove a probe file"))?;
    Ok(())
}

/// Writes `contents` to `path` atomically (temporary file in the same folder, fsync, rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), XtaskError> {
    let err = |e: std::io::Error| XtaskError::Io {
        path: path.display().to_string(),
        message: format!("cannot write: {e}"),
    };
    let tmp: PathBuf = {
        let mut name = path.file_name().unwrap_or_default().to_os_string();
        name.push(format!(".tmp-{}", std::process::id()));
        path.with_file_name(name)
    };
    let mut f = std::fs::File::create(&tmp).map_err(err)?;
    f.write_all(contents).map_err(err)?;
    f.sync_all().map_err(err)?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(err)
}

/// A CSV table built in memory and written atomically.
#[derive(Debug, Clone, Default)]
pub struct Csv {
    text: String,
}

impl Csv {
    /// A table with the given header columns.
    pub fn new(columns: &[&str]) -> Self {
        Self {
            text: format!("{}\n", columns.join(",")),
        }
    }

    /// Appends a row of numbers (full precision, shortest round-trip form).
    pub fn row(&mut self, values: &[f64]) {
        let cells: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
        self.text.push_str(&cells.join(","));
        self.text.push('\n');
    }

    /// Writes the table atomically.
    pub fn write(&self, path: &Path) -> Result<(), XtaskError> {
        write_atomic(path, self.text.as_bytes())
    }
}
