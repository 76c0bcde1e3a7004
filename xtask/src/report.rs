//! REPORT.md: every number the paper states next to ours, with the difference and a reason where they differ.

use std::fmt::Write as _;

/// One anchor: a number the paper states, and ours.
#[derive(Debug, Clone)]
pub struct Anchor {
    /// Where the paper states it (equation, figure, section).
    pub source: String,
    /// What it is.
    pub quantity: String,
    /// The paper's value, as printed.
    pub paper: f64,
    /// Our value.
    pub ours: f64,
    /// Allowed difference used by the tests.
    pub tolerance: f64,
    /// Why they differ, if they do.
    pub note: String,
}

/// The report, built section by section.
#[derive(Debug, Default)]
pub struct Report {
    anchors: Vec<Anchor>,
    sections: Vec<(String, String)>,
    timings: Vec<(String, f64)>,
}

impl Report {
    /// Adds an anchor row.
    pub fn anchor(
        &mut self,
        source: &str,
        quantity: &str,
        paper: f64,
        ours: f64,
        tolerance: f64,
        note: &str,
    ) {
        self.anchors.push(Anchor {
            source: source.into(),
            quantity: quantity.into(),
            paper,
            ours,
            tolerance,
            note: note.into(),
        });
    }

    /// Adds a free-form markdown section.
    pub fn section(&mut self, title: &str, body: String) {
        self.sections.push((title.into(), body));
    }

    /// Records the wall time of a stage.
    pub fn timing(&mut self, stage: &str, seconds: f64) {
        self.timings.push((stage.into(), seconds));
    }

    /// Renders the markdown.
    pub fn render(&self) -> String {
        let mut s = String::from("# Reproduction report\n\n");
        s.push_str(
            "Every number below is computed by `cargo xtask reproduce-figures`; nothing is typed in. The same \
             anchors are checked by the test suite.\n\n",
        );
        s.push_str("## Numbers the paper states\n\n");
        s.push_str("| source | quantity | paper | ours | difference | within tolerance | note |\n");
        s.push_str("|---|---|---|---|---|---|---|\n");
        for a in &self.anchors {
            let d = a.ours - a.paper;
            let ok = if d.abs() <= a.tolerance {
                "yes"
            } else {
                "**no**"
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.4} | {:+.4} | {} (± {}) | {} |",
                a.source, a.quantity, a.paper, a.ours, d, ok, a.tolerance, a.note
            );
        }
        for (title, body) in &self.sections {
            let _ = write!(s, "\n## {title}\n\n{body}\n");
        }
        s.push_str("\n## Run time of each stage\n\n| stage | seconds |\n|---|---|\n");
        for (stage, secs) in &self.timings {
            let _ = writeln!(s, "| {stage} | {secs:.3} |");
        }
        s.push_str("\n## Software and machine\n\n");
        let _ = writeln!(
            s,
            "- xtask {} (workspace version)",
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(s, "- compiler: {}", env!("XTASK_RUSTC_VERSION"));
        let _ = writeln!(s, "- libraries: {}", env!("XTASK_DEPENDENCY_VERSIONS"));
        let _ = writeln!(
            s,
            "- target: {} / {}",
            std::env::consts::ARCH,
            std::env::consts::OS
        );
        let cores = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        let _ = writeln!(s, "- logical cores available: {cores}");
        if let Ok(cpu) = std::fs::read_to_string("/proc/cpuinfo") {
            if let Some(model) = cpu.lines().find(|l| l.starts_with("model name")) {
                let _ = writeln!(s, "- cpu: {}", model.split(':').nth(1).unwrap_or("").trim());
            }
        }
        s
    }
}
