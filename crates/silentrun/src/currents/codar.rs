//! CODAR Tabular Format (CTF) LLUV files (being written).
