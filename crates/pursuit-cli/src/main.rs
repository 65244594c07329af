//! The `pursuit` binary: parse, run, and on failure print the whole error chain on one line and
//! exit with status 2. A closed standard output (`pursuit simulate ... | head -1`) ends the
//! command quietly with status 0, as ripgrep does.

use clap::{CommandFactory as _, FromArgMatches as _};

fn main() {
    // Negative numbers are values (`--games -1` is refused as a bad count, not as an unknown
    // flag `-1`).
    let command = pursuit_cli::Cli::command().mut_subcommands(|c| c.allow_negative_numbers(true));
    let cli = match command.try_get_matches().and_then(|m| pursuit_cli::Cli::from_arg_matches(&m)) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            eprintln!("{} (see --help)", pursuit_cli::usage_line(&e.render().to_string()));
            std::process::exit(2);
        }
    };
    if let Err(err) = pursuit_cli::run(cli) {
        if pursuit_cli::is_closed_pipe(&err) {
            std::process::exit(0);
        }
        eprintln!("error: {}", pursuit::error_line(&err));
        std::process::exit(2);
    }
}
