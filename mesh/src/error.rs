//! The crate's error type: every variant names the offending field, its value and the valid range.

/// Errors raised when building, validating, generating or reading a mesh.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// A facet refers to a vertex index that does not exist.
    #[error("facet {facet} refers to vertex {vertex}, but the mesh has only {n_vertices} vertices (valid: 0..{n_vertices})")]
    VertexOutOfRange {
        /// Facet index.
        facet: usize,
        /// Offending vertex index.
        vertex: u32,
        /// Number of vertices.
        n_vertices: usize,
    },
    /// A facet uses the same vertex twice.
    #[error("facet {facet} is degenerate: vertices {vertices:?} repeat an index")]
    DegenerateFacet {
        /// Facet index.
        facet: usize,
        /// Its vertices.
        vertices: [u32; 3],
    },
    /// The directed edge `from -> to` occurs in two facets: either two facets are
    /// oriented inconsistently or more than two facets share the edge.
    #[error("directed edge {from} -> {to} occurs in facets {first} and {second}: inconsistent orientation or non-manifold edge")]
    DuplicateDirectedEdge {
        /// Edge start.
        from: u32,
        /// Edge end.
        to: u32,
        /// First facet using it.
        first: usize,
        /// Second facet using it.
        second: usize,
    },
    /// The edge `from -> to` has no facet on its other side: the surface is not closed.
    #[error(
        "edge {from} -> {to} of facet {facet} has no opposite facet: the surface is not closed"
    )]
    OpenEdge {
        /// Edge start.
        from: u32,
        /// Edge end.
        to: u32,
        /// Facet owning the edge.
        facet: usize,
    },
    /// The facets around a vertex do not form a single fan.
    #[error("vertex {vertex} is non-manifold: its {n_facets} facets form more than one fan")]
    NonManifoldVertex {
        /// Vertex index.
        vertex: u32,
        /// Number of incident facets.
        n_facets: usize,
    },
    /// A vertex belongs to no facet.
    #[error("vertex {vertex} belongs to no facet")]
    IsolatedVertex {
        /// Vertex index.
        vertex: u32,
    },
    /// Arrays that must have one entry per vertex or per facet have another length.
    #[error("{field} has length {got}, expected {expected}")]
    LengthMismatch {
        /// Name of the array.
        field: &'static str,
        /// Its length.
        got: usize,
        /// The required length.
        expected: usize,
    },
    /// The mesh is not a connected genus-0 surface.
    #[error("mesh is not a topological sphere: Euler characteristic {euler_characteristic}, {components} connected component(s) (expected 2 and 1)")]
    NotASphere {
        /// V - E + F.
        euler_characteristic: i64,
        /// Number of connected components.
        components: usize,
    },
    /// A position is NaN or infinite.
    #[error("position of vertex {vertex} is not finite: {value:?}")]
    NonFinitePosition {
        /// Vertex index.
        vertex: usize,
        /// The coordinates.
        value: [f64; 3],
    },
    /// A scalar parameter is outside its valid range.
    #[error("{field} = {value} is outside the valid range {range}")]
    OutOfRange {
        /// Parameter name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The valid range, in words.
        range: &'static str,
    },
    /// The requested solid patch does not fit on the flat top of the vesicle.
    #[error("the solid outline (outer radius {outer_radius}) does not fit on the flat top of radius {disk_radius}: reduce phi_s ({phi_s}) or alpha ({alpha})")]
    OutlineDoesNotFit {
        /// Outer radius of the outline.
        outer_radius: f64,
        /// Radius of the flat top.
        disk_radius: f64,
        /// Requested solid fraction.
        phi_s: f64,
        /// Requested shape ratio.
        alpha: f64,
    },
    /// The rows of the rim-resolved band cannot cover the requested layer on one side of the
    /// outline (they would fold at a tip or notch, or leave the flat top).
    #[error("rim_layer_width = {rim_layer_width} does not fit: the band's rows fold or leave the flat top beyond {max_width} on one side of the outline (alpha {alpha}, phi_s {phi_s}); valid range (0, {max_width}]")]
    RimLayerDoesNotFit {
        /// The requested layer width ℓ (units of R).
        rim_layer_width: f64,
        /// The largest row distance that fits.
        max_width: f64,
        /// The shape ratio.
        alpha: f64,
        /// The solid fraction.
        phi_s: f64,
    },
    /// Mesh generation failed to meet a quality requirement.
    #[error("mesh generation failed: {0}")]
    Generation(String),
    /// A file could not be parsed.
    #[error("{format} parse error at line {line}: {message}")]
    Parse {
        /// File format ("PLY", "OBJ").
        format: &'static str,
        /// 1-based line number (0 when not line-based).
        line: usize,
        /// What went wrong.
        message: String,
    },
    /// A point of the target of [`crate::transfer::transfer_state`] lies on no facet of the source
    /// along its ray from the source's centroid.
    #[error("transfer: target point {point} at ({x:.6}, {y:.6}, {z:.6}) projects onto no facet of the source surface along the ray from its centroid (the source must be a closed surface star-shaped about its centroid, e.g. a generated composite mesh)")]
    TransferMiss {
        /// Index of the target point.
        point: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
        /// Its z coordinate.
        z: f64,
    },
    /// An I/O error.
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, MeshError>;
