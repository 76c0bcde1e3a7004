//! The `elastic` layer (work in progress; see the crate description).
