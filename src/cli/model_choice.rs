//! `--model heuristic|hele-shaw`: which squeeze a model command runs
//! (`docs/model.md §3`, or the cross-check of `docs/hele-shaw.md`).

use timplan::model::{ModelOptions, Routing};

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelChoice {
    /// The process model of docs/model.md (what the optimizer searches with).
    #[default]
    Heuristic,
    /// The Hele-Shaw cross-check of docs/hele-shaw.md (pressure-driven flow).
    HeleShaw,
}

impl ModelChoice {
    pub fn routing(self) -> Routing {
        match self {
            ModelChoice::Heuristic => Routing::Heuristic,
            ModelChoice::HeleShaw => Routing::HeleShaw,
        }
    }

    /// The default model options with this choice's routing.
    pub fn options(self) -> ModelOptions {
        ModelOptions {
            routing: self.routing(),
            ..ModelOptions::default()
        }
    }
}
