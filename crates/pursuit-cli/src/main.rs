//! The `pursuit` binary: parse, run, and on failure print the whole error chain on one line and
//! exit with status 2.

use clap::Parser;

fn main() {
    let cli = pursuit_cli::Cli::parse();
    if let Err(err) = pursuit_cli::run(cli) {
        let chain: Vec<String> = err.chain().map(ToString::to_string).collect();
        eprintln!("error: {}", chain.join(": ").replace('\n', " "));
        std::process::exit(2);
    }
}
