//! Static eikonal solvers (being written).
