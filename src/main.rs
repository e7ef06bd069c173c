//! The `pwac` binary: a thin shell over [`pwac::cli`].

fn main() {
    std::process::exit(pwac::cli::main());
}
