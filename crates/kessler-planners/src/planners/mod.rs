//! The planners. Each is a small options struct implementing [`crate::Planner`]; every
//! option has a documented default (`Default`).

pub mod beam;
pub mod exact;
pub mod fixed;
pub mod ga;
pub mod greedy;
pub mod local;
pub mod mcts;
pub mod random;

pub use beam::BeamPlanner;
pub use exact::{ExactMethod, ExactPlanner};
pub use fixed::FixedOrder;
pub use ga::GaPlanner;
pub use greedy::GreedyPlanner;
pub use local::{LocalOptions, LocalSearch, Strategy};
pub use mcts::{MctsPlanner, Rollout};
pub use random::RandomPlanner;
