//! Triangulated unit spheres: the recursive icosphere and the class-I geodesic sphere.

use crate::error::{MeshError, Result};
use crate::surface::Surface;
use crate::topology::Region;
use nalgebra::Vector3;
use std::collections::HashMap;

/// The regular icosahedron inscribed in the unit sphere, facets counter-clockwise outside.
pub fn icosahedron() -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let phi = (1.0 + 5.0f64.sqrt()) / 2.0;
    let raw = [
        [-1.0, phi, 0.0],
        [1.0, phi, 0.0],
        [-1.0, -phi, 0.0],
        [1.0, -phi, 0.0],
        [0.0, -1.0, phi],
        [0.0, 1.0, phi],
        [0.0, -1.0, -phi],
        [0.0, 1.0, -phi],
        [phi, 0.0, -1.0],
        [phi, 0.0, 1.0],
        [-phi, 0.0, -1.0],
        [-phi, 0.0, 1.0],
    ];
    let pos: Vec<Vector3<f64>> = raw
        .iter()
        .map(|p| Vector3::new(p[0], p[1], p[2]).normalize())
        .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for t in &mut tris {
        let (a, b, c) = (pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
        if (b - a).cross(&(c - a)).dot(&(a + b + c)) < 0.0 {
            t.swap(1, 2);
        }
    }
    (pos, tris)
}

/// Unit icosphere: the icosahedron with `subdivisions` rounds of 4-to-1 midpoint refinement,
/// every new vertex projected onto the unit sphere. `20·4^s` facets; `subdivisions ≤ 8`.
///
/// ```
/// let s = mesh::icosphere(1).unwrap();
/// assert_eq!((s.n_vertices(), s.n_facets()), (42, 80));
/// ```
pub fn icosphere(subdivisions: u32) -> Result<Surface> {
    if subdivisions > 8 {
        return Err(MeshError::OutOfRange {
            field: "subdivisions",
            value: subdivisions as f64,
            range: "0..=8",
        });
    }
    let (mut pos, mut tris) = icosahedron();
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(tris.len() * 3 / 2);
        let mut next = Vec::with_capacity(tris.len() * 4);
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<Vector3<f64>>| -> u32 {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                let p = (pos[a as usize] + pos[b as usize]).normalize();
                pos.push(p);
                (pos.len() - 1) as u32
            })
        };
        for &[a, b, c] in &tris {
            let ab = midpoint(a, b, &mut pos);
            let bc = midpoint(b, c, &mut pos);
            let ca = midpoint(c, a, &mut pos);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    let n = tris.len();
    Surface::new(pos, tris, vec![Region::Fluid; n])
}

/// Class-I geodesic sphere of frequency `n`: every icosahedron face split into `n²` triangles
/// on its barycentric grid, grid points projected onto the unit sphere. `20 n²` facets,
/// `10 n² + 2` vertices; any `1 ≤ n ≤ 200`.
///
/// ```
/// let s = mesh::geodesic_sphere(3).unwrap();
/// assert_eq!((s.n_vertices(), s.n_facets()), (92, 180));
/// ```
pub fn geodesic_sphere(frequency: u32) -> Result<Surface> {
    if !(1..=200).contains(&frequency) {
        return Err(MeshError::OutOfRange {
            field: "frequency",
            value: frequency as f64,
            range: "1..=200",
        });
    }
    let n = frequency;
    let (corners, faces) = icosahedron();
    let mut index: HashMap<[(u32, u32); 3], u32> = HashMap::new();
    let mut pos: Vec<Vector3<f64>> = Vec::with_capacity(10 * (n * n) as usize + 2);
    let mut tris = Vec::with_capacity(20 * (n * n) as usize);
    for &[a, b, c] in &faces {
        // Grid point (i, j): weights (n − i − j, i, j) on corners (a, b, c).
        let mut id = |i: u32, j: u32, pos: &mut Vec<Vector3<f64>>| -> u32 {
            let mut w = [(a, n - i - j), (b, i), (c, j)];
            w.sort();
            let mut key = [(u32::MAX, 0); 3];
            let mut m = 0;
            for &(v, wt) in &w {
                if wt > 0 {
                    key[m] = (v, wt);
                    m += 1;
                }
            }
            *index.entry(key).or_insert_with(|| {
                let mut p = Vector3::zeros();
                for &(v, wt) in &key[..m] {
                    p += corners[v as usize] * wt as f64;
                }
                pos.push(p.normalize());
                (pos.len() - 1) as u32
            })
        };
        for j in 0..n {
            for i in 0..(n - j) {
                let p00 = id(i, j, &mut pos);
                let p10 = id(i + 1, j, &mut pos);
                let p01 = id(i, j + 1, &mut pos);
                tris.push([p00, p10, p01]);
                if i + j + 1 < n {
                    let p11 = id(i + 1, j + 1, &mut pos);
                    tris.push([p10, p11, p01]);
                }
            }
        }
    }
    let nf = tris.len();
    Surface::new(pos, tris, vec![Region::Fluid; nf])
}
