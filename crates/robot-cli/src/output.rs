//! What the commands print on stdout. A reader may stop early (`robot-client review log.mcap | head`): then the
//! program ends quietly and successfully, as command-line tools do, instead of panicking on the closed pipe as
//! `println!` would.

use std::io::Write as _;

/// Prints to stdout, as `print!`; a closed pipe ends the program quietly.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!($($arg)*))
    };
}

/// Prints a line to stdout, as `println!`; a closed pipe ends the program quietly.
macro_rules! outln {
    () => {
        $crate::output::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// Writes `text` to stdout and flushes it. A reader that has gone ends the program with success; any other
/// failure to write ends it with the error, as one line on stderr.
pub(crate) fn write_stdout(text: std::fmt::Arguments<'_>) {
    let mut stdout = std::io::stdout().lock();
    if let Err(error) = stdout.write_fmt(text).and_then(|()| stdout.flush()) {
        if error.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to stdout: {error}");
        std::process::exit(1);
    }
}
