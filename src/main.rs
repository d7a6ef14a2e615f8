//! The `squirm` binary: parse the command line, run the command, map any failure to one
//! `error:` line on stderr and its exit code.

use clap::Parser;

fn main() {
    let cli = match squirm::cli::args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            let code = if error.use_stderr() { 2 } else { 0 };
            let _ = error.print();
            std::process::exit(code);
        }
    };
    // No panic message or backtrace may reach a user: a panic is a bug, reported in one line.
    std::panic::set_hook(Box::new(|info| {
        let location = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        eprintln!("error: internal error{location}; please report it with the command that caused it");
        squirm::ranks::end_job_after_panic();
    }));
    if let Err(error) = squirm::cli::execute(cli) {
        error.report();
        std::process::exit(error.exit_code());
    }
}
