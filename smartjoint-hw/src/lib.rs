//! # smartjoint-hw (not built yet)
//!
//! Will hold the Aim-TTi CPX200 and NDI Aurora drivers, their emulators on
//! pseudo-terminals and the real-time loop of SPEC §5. Nothing of that
//! exists yet; this crate only re-exports the core so the workspace layout
//! is in place.

pub use smartjoint_core as core;
