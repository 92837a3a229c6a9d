//! The `tbi` binary: a thin shell over [`tbi_study::cli`].
fn main() {
    std::process::exit(tbi_study::cli::main());
}
