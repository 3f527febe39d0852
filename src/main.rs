//! `brash` — the command line: run a scene, replay a recording into a node, inspect a recording,
//! import a measured series. It parses, calls the library, and maps errors to exit codes (0
//! success, 1 the run or check failed, 2 bad input: nothing was started or overwritten).

use std::process::ExitCode;

fn main() -> ExitCode {
    match brash::cli::run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("brash: {e}");
            e.exit_code()
        }
    }
}
