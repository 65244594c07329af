//! The `pursuit` binary: parse, run, and on failure print the whole error chain on one line and
//! exit with status 2. A closed standard output (`pursuit simulate ... | head -1`) ends the
//! command quietly with status 0, as ripgrep does.

use clap::Parser as _;

fn main() {
    let cli = match pursuit_cli::Cli::try_parse() {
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
            // A usage error on one line, like every other refusal.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid arguments").trim_end();
            eprintln!("{first} (see --help)");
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
