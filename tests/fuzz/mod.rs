//! Fuzz targets on the stable toolchain (proptest-driven mutation of valid seed inputs): every
//! reader of user files (scenario, camera JSON, depth PNG, STL/OBJ/PLY, MCAP, RRD) returns `Ok`
//! or a clear error on any mutation of a valid input (byte flips and overwrites, cut-offs,
//! insertions, duplicated runs), never a panic. The planner gets
//! arbitrary clouds and grasps. The suite runs a short smoke pass of each (64 cases, fixed seed);
//! a long run is `FUZZ_CASES=20000 FUZZ_SEED=7 cargo test --test main fuzz:: -- --test-threads 1`
//! (see docs/fuzzing.md). The seeds ("corpus") are the shipped scenarios and fixtures, the real
//! OpenNI2 depth frame, and a small session recorded to MCAP and to Rerun by the recorders.

mod mutate;
mod readers;
mod seeds;

/// The run's configuration: `FUZZ_CASES` cases per target (a short smoke run of 64 by default)
/// from the fixed seed `FUZZ_SEED` (0 by default, so the suite's run is the same every time).
fn config() -> proptest::test_runner::Config {
    let number = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<u64>().ok());
    proptest::test_runner::Config {
        cases: number("FUZZ_CASES").map_or(64, |c| c.min(u64::from(u32::MAX)) as u32),
        rng_seed: proptest::test_runner::RngSeed::Fixed(number("FUZZ_SEED").unwrap_or(0)),
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    }
}
