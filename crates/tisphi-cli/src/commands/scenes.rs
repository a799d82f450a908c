//! `tisphi scenes`: the bundled scenes, one line each.

use std::process::ExitCode;

/// Prints the list of the bundled scenes.
pub fn run() -> ExitCode {
    print!("{}", crate::scenes::list());
    ExitCode::SUCCESS
}
