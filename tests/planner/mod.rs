//! The planner of section III, end to end.

mod check;
mod continuation;
mod flat_tools;
mod observed;
mod oracle;
mod paper_cases;
mod properties;
mod push_height;
mod rules;
mod tolerance;
