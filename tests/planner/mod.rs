//! The planner of section III, end to end.

mod paper_cases;
mod properties;
mod rules;
