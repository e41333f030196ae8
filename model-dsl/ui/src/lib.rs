//! No code: the crate holds the trybuild UI cases of `model!` (`tests/ui.rs`, `tests/ui/`), so
//! that trybuild compiles them against the few crates an expansion needs.
