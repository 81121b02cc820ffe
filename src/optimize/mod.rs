//! Optimization (`docs/optimizer.md`): our own CMA-ES, and the runs, split
//! products, one stroke per group of cooling regions, studies and the
//! expert comparison built on it.

pub mod cmaes;
pub mod compare;
pub mod deliver;
pub mod groups;
pub mod machine;
pub mod runs;
pub mod search;
pub mod skeleton;
pub mod split;
pub mod start;
pub mod study;
