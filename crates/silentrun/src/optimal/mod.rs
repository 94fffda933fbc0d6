//! Globally optimal minimum-exposure paths: the reference every strategy is
//! measured against. Plain data in (a cost grid or a cost function), plain
//! data out (values and paths).

pub mod breach;
pub mod fmm;
pub mod free_end;
pub mod reference;
pub mod spacetime;

/// A cost per unit length on the nodes of a [`Grid`](crate::geometry::Grid)
/// (metres); positive, or `f64::INFINITY` at an impassable node (an
/// obstacle). The input of [`fmm`].
pub type CostGrid = crate::geometry::Grid<f64>;

/// The minimal accumulated cost T from the sources on the nodes of a
/// [`Grid`](crate::geometry::Grid); `f64::INFINITY` where unreachable. The
/// output of [`fmm`]: the same type as [`CostGrid`], named for what it holds.
pub type Arrival = crate::geometry::Grid<f64>;
