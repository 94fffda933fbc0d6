//! REMUS 100 dynamics (being written).
