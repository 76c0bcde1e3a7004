//! Helpers shared by the cross-crate test files (each file is its own crate; `mod common;` includes this one).

/// The prolate start of `minimize/tests/vesicle.rs`: an icosphere stretched along z and
/// squeezed along x, so that ∇A and ∇V are independent.
pub fn prolate_start(subdivisions: u32) -> mesh::Surface {
    let mut surface = mesh::icosphere(subdivisions).unwrap();
    for p in surface.positions_mut() {
        p.z *= 1.25;
        p.x *= 0.95;
    }
    surface
}

/// A scratch directory under the system's temporary folder, removed when the test ends, passed or
/// failed (kept when `KEEP_TEST_DIRS` is set, for inspection).
// Each test file is its own crate: the files that run no external program leave this unused.
#[allow(dead_code)]
pub struct WorkDir(std::path::PathBuf);

#[allow(dead_code)]
impl WorkDir {
    /// `TMP/<name>-<pid>`, created empty.
    pub fn new(name: &str) -> Self {
        let d = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Self(d)
    }

    /// The directory.
    pub fn path(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for WorkDir {
    fn drop(&mut self) {
        if std::env::var_os("KEEP_TEST_DIRS").is_none() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}
