//! G-code, the language alone: the parser (words with positions), the modal
//! interpreter into canonical moves, and what those moves lay. It depends on
//! nothing above it; the emitter, which renders a machine plan, lives in
//! `machine::emit`. Importer and emitter meet in the canonical moves of
//! `canon`, not in text (`spec/programs.md`).
//!
//! Reading a program: `parse` (text → blocks of words), `interp` (blocks →
//! canonical moves under `options::ReadOptions`), `import` (moves → strokes,
//! amounts and dots → `crate::path::Path`). `rs274` reads LinuxCNC's own
//! interpreter output into the same moves, as the reference in tests.

pub mod arc;
pub mod canon;
pub mod codes;
pub mod error;
pub mod import;
pub mod interp;
mod modal;
pub mod options;
pub mod parse;
pub mod rs274;
