//! Command-line interface (filled in by the subcommands).
