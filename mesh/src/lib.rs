//! The `mesh` layer (work in progress; see the crate description).
