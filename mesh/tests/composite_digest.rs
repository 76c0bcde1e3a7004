//! The composite-vesicle generator's exact output (SI section 4, Figure S5), pinned by a digest
//! of every position bit, facet, label and symmetry table, so that a restructuring of the
//! generator is shown to produce the same meshes bit for bit.
//!
//! The digests are those of x86_64 Linux (glibc's `sin`, `cos`, `atan2`); another platform's
//! libm may round differently in the last bit, so the comparison runs there only.

use mesh::{composite_vesicle, CompositeMesh, CompositeSpec};

/// FNV-1a, 64 bit: a stable digest (std's `DefaultHasher` may change between releases).
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
}

fn digest(m: &CompositeMesh) -> u64 {
    let mut h = Fnv::new();
    let s = &m.surface;
    for p in s.positions().iter().chain(&m.reference_positions) {
        [p.x, p.y, p.z].iter().for_each(|&c| h.f64(c));
    }
    for t in s.triangles() {
        t.iter().for_each(|&v| h.u64(u64::from(v)));
    }
    s.regions().iter().for_each(|r| h.u64(r.code() as u64));
    m.boundary_loop.iter().for_each(|&v| h.u64(u64::from(v)));
    for v in [
        m.outline.a,
        m.outline.r0,
        m.disk_radius,
        m.cap_depth,
        m.outline_edge,
        m.background_edge,
    ] {
        h.f64(v);
    }
    let w = &m.symmetry;
    h.u64(w.n_wedge_vertices as u64);
    w.wedge_vertex.iter().for_each(|&v| h.u64(u64::from(v)));
    w.vertex_sector.iter().for_each(|&v| h.u64(u64::from(v)));
    w.wedge_facet.iter().for_each(|&v| h.u64(u64::from(v)));
    w.facet_sector.iter().for_each(|&v| h.u64(u64::from(v)));
    w.on_mirror_a.iter().for_each(|&v| h.u64(u64::from(v)));
    w.on_mirror_b.iter().for_each(|&v| h.u64(u64::from(v)));
    h.0
}

/// α = 1, 1.4, 2.1, 3.5 (Figure 3's shapes) at φs = 0.02 and 0.08, background target 1500.
const PINNED: [(f64, f64, usize, u64); 8] = [
    (1.0, 0.02, 5880, 0x2931_1f45_2d89_0ee1),
    (1.0, 0.08, 4920, 0x7430_4693_e444_79e1),
    (1.4, 0.02, 6264, 0xcd9c_bd34_a75d_24d9),
    (1.4, 0.08, 5328, 0xd0c0_5de3_a7a0_f772),
    (2.1, 0.02, 8760, 0x1358_2545_b498_3c52),
    (2.1, 0.08, 7944, 0xac57_ce67_ca66_adfa),
    (3.5, 0.02, 13068, 0x6d03_48d5_1c23_36ba),
    (3.5, 0.08, 12264, 0x68fa_e793_4a93_41a7),
];

#[test]
fn composite_meshes_are_bit_for_bit_the_pinned_ones() {
    let mut report = String::new();
    let mut same = true;
    for &(alpha, phi_s, facets, want) in &PINNED {
        let m = composite_vesicle(&CompositeSpec::new(alpha, phi_s, 1500)).unwrap();
        let got = (m.surface.n_facets(), digest(&m));
        report += &format!("    ({alpha:?}, {phi_s:?}, {}, 0x{:016x}),\n", got.0, got.1);
        same &= got == (facets, want);
    }
    if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        assert!(same, "composite meshes changed; now:\n{report}");
    }
}
