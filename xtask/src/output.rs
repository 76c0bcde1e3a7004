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

/// Writes `contents` to `path` atomically (temporary file in the same folder, fsync, rename); on failure the
/// temporary file is removed and `path` is as it was.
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
    let written = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(contents).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path));
    if written.is_err() {
        // Never leave the temporary file behind (a full disk, a folder removed meanwhile).
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(err)
}

/// A CSV table built in memory (through the `csv` crate: a field that needs it is quoted) and written atomically.
#[derive(Debug, Clone, Default)]
pub struct Csv {
    text: String,
}

impl Csv {
    /// A table with the given header columns.
    pub fn new(columns: &[&str]) -> Self {
        let mut t = Self::default();
        t.push_record(columns);
        t
    }

    fn push_record<S: AsRef<[u8]>>(&mut self, cells: &[S]) {
        let mut w = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(Vec::new());
        // Writing into a Vec cannot fail, and the cells are UTF-8 text.
        if w.write_record(cells).is_ok() {
            if let Ok(bytes) = w.into_inner() {
                self.text.push_str(&String::from_utf8_lossy(&bytes));
            }
        }
    }

    /// Appends a row of numbers (full precision, shortest round-trip form).
    pub fn row(&mut self, values: &[f64]) {
        let cells: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
        self.push_record(&cells);
    }

    /// Writes the table atomically.
    pub fn write(&self, path: &Path) -> Result<(), XtaskError> {
        write_atomic(path, self.text.as_bytes())
    }
}
