//! Globally optimal minimum-exposure paths: the reference every strategy is
//! measured against. Plain data in (a cost grid or a cost function), plain
//! data out (values and paths).

pub mod breach;
pub mod fmm;
pub mod free_end;
mod grid;
pub mod reference;
pub mod spacetime;

pub use grid::{Arrival, CostGrid};
