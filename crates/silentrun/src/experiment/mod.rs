//! Experiments over many runs: the paper's Table I ([`compare`]) and the
//! strategies' gaps to the globally optimal paths ([`optimal_gaps`]).

mod compare;
mod optimal;

pub use compare::{
    CompareReport, CompareRun, PAPER_TABLE_I, Stat, StrategySummary, compare, compare_in, strategies_named,
};
pub use optimal::{FREE_END_H_M, OptimalSummary, StrategyGap, optimal_gaps};
