//! The `inhand` binary: everything lives in [`inhand::cli`].

fn main() {
    std::process::exit(inhand::cli::main());
}
