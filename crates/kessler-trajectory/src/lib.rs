//! Trajectories for kessler: where the chaser is along a flown plan, and the two ways out of
//! it — files other tools read, and a page to look at.
//!
//! - [`trajectory`]: the chaser's path through a flown plan (segments: parking, legs, stays),
//!   its state at any time; a fleet's spacecraft, one per mission, under Kepler + J2.
//! - [`export`]: that path as CCSDS OEM 2.0, CZML or CSV (`kessler export`).
//! - [`view`]: the self-contained 3D page of plans (`kessler view`; three.js vendored in
//!   assets/view/); [`fleet_view`]: the same page for a fleet's missions.

pub mod export;
pub mod fleet_view;
pub mod trajectory;
pub mod view;
