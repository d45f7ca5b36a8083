//! The plotting setup of the library (embedded font, colour map), for the command's own
//! figures.

pub use kessler_eval::plot::{FONT, init_fonts};
