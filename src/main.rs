//! The `pwac` binary: a thin shell over [`pwac::cli`].
#![forbid(unsafe_code)]

fn main() {
    std::process::exit(pwac::cli::main());
}
