//! Records the compiler and key library versions for REPORT.md.

fn main() {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = std::process::Command::new(rustc)
        .arg("-V")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=XTASK_RUSTC_VERSION={version}");
    let lock = std::fs::read_to_string("../Cargo.lock").unwrap_or_default();
    let mut found = Vec::new();
    let mut lines = lock.lines();
    while let Some(line) = lines.next() {
        if let Some(name) = line
            .strip_prefix("name = \"")
            .and_then(|n| n.strip_suffix('"'))
        {
            if ["faer", "nalgebra", "num-dual", "spade", "plotters", "rayon"].contains(&name) {
                if let Some(v) = lines
                    .next()
                    .and_then(|l| l.strip_prefix("version = \""))
                    .and_then(|v| v.strip_suffix('"'))
                {
                    found.push(format!("{name} {v}"));
                }
            }
        }
    }
    println!(
        "cargo:rustc-env=XTASK_DEPENDENCY_VERSIONS={}",
        found.join(", ")
    );
    println!("cargo:rerun-if-changed=../Cargo.lock");
}
