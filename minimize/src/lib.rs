//! The `minimize` layer (work in progress; see the crate description).
