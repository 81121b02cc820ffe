//! The process model's physics as properties (`docs/model.md` §2–§3 and the
//! issue "The process model", section "Must show"): volume is conserved,
//! beads and dots spread to the areas that volume over gap gives, mirrored
//! inputs give mirrored outputs, a closed ring traps air, and the
//! discretisation converges. Each module states one property.

#[path = "model_properties/support.rs"]
mod support;

#[path = "model_properties/conservation.rs"]
mod conservation;

#[path = "model_properties/spreading.rs"]
mod spreading;

#[path = "model_properties/mirror.rs"]
mod mirror;

#[path = "model_properties/voids.rs"]
mod voids;

#[path = "model_properties/convergence.rs"]
mod convergence;

#[path = "model_properties/amount.rs"]
mod amount;

#[path = "model_properties/lost.rs"]
mod lost;
