//! timplan: coverage path planning for thermal interface material.
//!
//! The library does all the work; the `timplan` binary (`src/main.rs`,
//! `src/cli/`) only wires files to it. Modules depend downward:
//! `cli → optimize / machine / gcode / report → model → product / path / geom`.

pub mod clock;
pub mod drawing;
pub mod fsio;
pub mod gcode;
pub mod geom;
pub mod machine;
pub mod model;
pub mod optimize;
pub mod path;
pub mod product;
pub mod report;
