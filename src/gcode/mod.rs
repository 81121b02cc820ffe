//! G-code, the language alone: the parser (words with positions), the modal
//! interpreter into canonical moves, and what those moves lay. It depends on
//! nothing above it; the emitter, which renders a machine plan, lives in
//! `machine::emit`. Importer and emitter meet in the canonical moves of
//! `canon`, not in text (`docs/programs.md`).
//!
//! Reading a program: `parse` (text → blocks of words, `expr` values and
//! `oword` statements), `flow` (runs the lines, O-word control flow),
//! `values` (expressions and `params` evaluated), `interp` (blocks →
//! canonical moves under `options::ReadOptions`; `coords` for work
//! offsets), `import` (moves → strokes,
//! amounts and dots → `crate::path::Path`). `rs274` reads LinuxCNC's own
//! interpreter output into the same moves, as the reference in tests.

pub mod arc;
pub mod canon;
pub mod codes;
mod coords;
pub mod error;
pub mod expr;
mod flow;
pub mod import;
pub mod interp;
mod modal;
pub mod options;
pub mod oword;
pub mod params;
pub mod parse;
pub mod rs274;
mod values;
