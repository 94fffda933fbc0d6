//! Space-time optimal paths (being written).
