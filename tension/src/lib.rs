//! The `tension` layer (work in progress; see the crate description).
