//! Lambert arcs, transfer models and the leg oracle.
//!
//! - [`bound`]: a Δv lower bound of any leg between two states, without a Lambert solve.
//! - [`lambert`]: Lambert arcs (Izzo 2015 via `lambert_izzo`) that turn in a requested sense,
//!   with typed errors and finite outputs, and the two-impulse Δv of an arc (SPEC §4).
//! - [`lambert_csv`]: the batch Lambert CSV format (`kessler lambert`, the pykep reference).
//! - [`track`]: where the chaser and the objects are at any scenario time (parking orbit,
//!   SGP4, SGP4 tabulated and interpolated).
//! - [`model`]: the `paper` and `min-time` transfer models behind one trait (SPEC §4).
//! - [`phasing`]: the `phasing` model of budgeted campaigns (SPEC §10): the least-Δv leg in a
//!   departure window, and its window lower bound; the chaser's J2-drifting parking orbit.
//! - [`oracle`]: one scenario's legs, cached and thread-safe.
//! - [`drift_leg`]: long legs in a J2 field that let the nodal drift turn the plane (GTOC9),
//!   and their cheap Δv estimate.
//! - [`tour`]: flying a visiting order: TTR and Δv.

pub mod bound;
pub mod drift_leg;
pub mod impulse_nlp;
mod izzo;
pub mod j2_leg;
pub mod lambert;
pub mod lambert_csv;
mod minimise;
pub mod model;
pub mod oracle;
mod paper_search;
pub mod phasing;
pub mod tour;
pub mod track;

pub use bound::dv_lower_bound_km_s;
pub use drift_leg::DriftModel;
pub use lambert::{
    Branch, BranchStart, LambertArc, LambertBranches, LambertSolveError, solve_lambert,
    solve_lambert_each, solve_lambert_single, two_impulse_dv,
};
pub use model::{
    Leg, LegError, MAX_GRID_POINTS, MinTimeModel, ModelParamError, PaperModel, PorkchopGrid,
    TransferModel,
};
pub use oracle::{LegOracle, Origin};
pub use paper_search::COARSE_STRIDE;
pub use phasing::{DriftingOrbit, PhasingModel, span_lower_bound_km_s};
pub use tour::{Tour, fly};
