//! The files of a sweep: the results file and its failures file, read and written through the `csv` crate.
//!
//! A file is ours when its first line is exactly the header this sweep writes. Every other existing file is refused
//! before anything is written to it ([`MorphologyError::ForeignFile`]): the header is compared first, and only then,
//! in a file that is ours, is a torn last line (an interrupted append) cut off. A new file is created with its
//! header in place (written to a temporary name, then hard-linked to the final name, which fails if another process
//! created it meanwhile), so that a file of ours never lacks its header.

use std::{
    collections::{BTreeMap, HashSet},
    fs::{File, OpenOptions},
    io::Write,
    path::{Path, PathBuf},
};

use crate::error::{MorphologyError, Result};

/// The header and the identity width of a sweep's results file.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layout {
    /// Every column: the key columns, the settings, the value columns.
    pub columns: Vec<String>,
    /// The key columns and the settings: the cells that identify a row.
    pub identity_width: usize,
}

impl Layout {
    /// The header line, with its newline.
    pub fn header_line(&self) -> Result<String> {
        record_line(&self.columns, Path::new("(header)"))
    }
}

fn results_err(path: &Path, message: String) -> MorphologyError {
    MorphologyError::ResultsFile {
        path: path.display().to_string(),
        message,
    }
}

/// One CSV record (quoted where a field needs it) with its newline.
pub(crate) fn record_line<S: AsRef<[u8]>>(cells: &[S], path: &Path) -> Result<String> {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(cells)
        .map_err(|e| results_err(path, format!("cannot format a record: {e}")))?;
    let bytes = w
        .into_inner()
        .map_err(|e| results_err(path, format!("cannot format a record: {e}")))?;
    String::from_utf8(bytes).map_err(|e| results_err(path, format!("not UTF-8: {e}")))
}

/// The text of `path` if it exists and starts with `header` (a file of ours); `None` if it does not exist; a
/// [`MorphologyError::ForeignFile`] otherwise. Reads only.
pub(crate) fn read_ours(path: &Path, header: &str, what: &str) -> Result<Option<String>> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(results_err(path, format!("cannot read: {e}"))),
    };
    let foreign = |found: String| {
        MorphologyError::ForeignFile {
        path: path.display().to_string(),
        message: format!(
            "exists and is not a {what} of this sweep (its first line is {found}, expected `{}`); it is left \
             untouched: choose another output file",
            header.trim_end()
        ),
    }
    };
    let text = String::from_utf8(bytes).map_err(|_| foreign("not UTF-8 text".into()))?;
    if !text.starts_with(header) {
        let first = text.lines().next().unwrap_or("");
        let shown: String = first.chars().take(120).collect();
        return Err(foreign(if text.is_empty() {
            "missing: the file is empty".into()
        } else {
            format!("`{shown}`")
        }));
    }
    Ok(Some(text))
}

/// Creates `path` holding `header` (and its folder), unless it exists; returns whether it created it.
pub(crate) fn create_with_header(path: &Path, header: &str) -> Result<bool> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| results_err(path, format!("cannot create the folder: {e}")))?;
    }
    let tmp = sibling(path, &format!(".tmp-{}", std::process::id()));
    let written = File::create(&tmp)
        .and_then(|mut f| f.write_all(header.as_bytes()).and_then(|_| f.sync_all()))
        .map_err(|e| results_err(path, format!("cannot create: {e}")));
    let linked = written.and_then(|_| match std::fs::hard_link(&tmp, path) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
        Err(e) => Err(results_err(path, format!("cannot create: {e}"))),
    });
    let _ = std::fs::remove_file(&tmp);
    linked
}

/// `path` with `suffix` appended to its full file name (`shared.csv` → `shared.csv.lock`).
pub(crate) fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(suffix);
    path.with_file_name(name)
}

/// Cuts a torn last line (text after the last newline) off a file of ours whose contents are `text`; returns the
/// text kept.
pub(crate) fn cut_torn_line<'t>(path: &Path, text: &'t str) -> Result<&'t str> {
    let keep = text.rfind('\n').map_or(0, |i| i + 1);
    if keep < text.len() {
        OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|f| f.set_len(keep as u64).and_then(|_| f.sync_all()))
            .map_err(|e| results_err(path, format!("cannot repair a torn last line: {e}")))?;
    }
    Ok(&text[..keep])
}

/// The data records of `text` (header skipped), each with its 1-based line number. A last line without its newline
/// (a write in flight or torn) is left out. Every record must have `width` fields.
pub(crate) fn records(path: &Path, text: &str, width: usize) -> Result<Vec<(usize, Vec<String>)>> {
    let complete = &text[..text.rfind('\n').map_or(0, |i| i + 1)];
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(complete.as_bytes());
    let mut out = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| results_err(path, format!("not valid CSV: {e}")))?;
        let line = rec.position().map_or(0, |p| p.line() as usize);
        if rec.len() != width {
            return Err(results_err(
                path,
                format!("line {line}: {} fields, expected {width}", rec.len()),
            ));
        }
        out.push((line, rec.iter().map(str::to_string).collect()));
    }
    Ok(out)
}

/// Opens the results file for appending: creates it with its header, or checks that it is ours and repairs a torn
/// last line. Returns the file and the identities (key and settings cells joined by commas) already present.
pub(crate) fn open_results(path: &Path, layout: &Layout) -> Result<(File, HashSet<String>)> {
    let header = layout.header_line()?;
    let text = match read_ours(path, &header, "results file")? {
        Some(t) => t,
        None => {
            create_with_header(path, &header)?;
            read_ours(path, &header, "results file")?.unwrap_or_default()
        }
    };
    let kept = cut_torn_line(path, &text)?;
    let mut done = HashSet::new();
    for (_, cells) in records(path, kept, layout.columns.len())? {
        done.insert(cells[..layout.identity_width].join(","));
    }
    let file = OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| results_err(path, format!("cannot open for appending: {e}")))?;
    Ok((file, done))
}

/// Appends one record in one write, flushed to disk.
pub(crate) fn append(file: &mut File, path: &Path, cells: &[String]) -> Result<()> {
    let line = record_line(cells, path)?;
    file.write_all(line.as_bytes())
        .and_then(|_| file.sync_data())
        .map_err(|e| results_err(path, format!("cannot append: {e}")))
}

/// The failures recorded by earlier runs (identity → message); none if the file does not exist.
pub(crate) fn read_failures(path: &Path, layout: &Layout) -> Result<BTreeMap<String, String>> {
    let header = layout.header_line()?;
    let Some(text) = read_ours(path, &header, "failures file")? else {
        return Ok(BTreeMap::new());
    };
    Ok(records(path, &text, layout.columns.len())?
        .into_iter()
        .map(|(_, mut cells)| {
            let message = cells.pop().unwrap_or_default();
            (cells.join(","), message)
        })
        .collect())
}

/// Opens the failures file for appending (created with its header; a torn last line cut off).
pub(crate) fn open_failures(path: &Path, layout: &Layout) -> Result<File> {
    let header = layout.header_line()?;
    match read_ours(path, &header, "failures file")? {
        Some(text) => {
            cut_torn_line(path, &text)?;
        }
        None => {
            create_with_header(path, &header)?;
            read_ours(path, &header, "failures file")?;
        }
    }
    OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| results_err(path, format!("cannot open for appending: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_with_commas_and_quotes_is_one_quoted_field() {
        let line = record_line(&["1", "a, b \"c\""], Path::new("x")).unwrap();
        assert_eq!(line, "1,\"a, b \"\"c\"\"\"\n");
        let recs = records(Path::new("x"), &format!("k,e\n{line}"), 2).unwrap();
        assert_eq!(recs[0].1, vec!["1".to_string(), "a, b \"c\"".into()]);
        assert_eq!(recs[0].0, 2);
    }

    #[test]
    fn sibling_keeps_the_full_name() {
        assert_eq!(
            sibling(Path::new("d/shared.csv"), ".lock"),
            Path::new("d/shared.csv.lock")
        );
    }
}
