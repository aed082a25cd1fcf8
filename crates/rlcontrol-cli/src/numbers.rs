//! Numeric flags: every option that takes a value accepts a negative number (`--ridge -1` is
//! the value -1, not an unknown flag `-1`), and the value parsers of the numeric flags say
//! what range a value must be in, so that a wrong one is refused on one line naming the flag:
//! `invalid setting --max-iterations = -1: must be ≥ 1`.
//!
//! The parsers refuse what the flags' types and meanings rule out (a negative count, seed or
//! index; a negative ridge term or tolerance); the library checks the rest when the settings
//! are applied, in its own words (`--max-iterations 0`: at least 1, `--min-samples-split 1`:
//! at least 2, `--max-features` at most the input dimension).

use std::process::ExitCode;

use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::{Command, CommandFactory, FromArgMatches};

/// The command line parsed into `T`, its options taking negative numbers as values
/// ([`negative_numbers`]). Help and version are printed and end the process as clap does; a
/// value its parser refuses is reported on one line ([`refused_value`]); other errors are
/// clap's.
pub fn parse<T: CommandFactory + FromArgMatches>() -> Result<T, ExitCode> {
    let parsed = negative_numbers(T::command())
        .try_get_matches()
        .and_then(|matches| T::from_arg_matches(&matches));
    match parsed {
        Ok(parsed) => Ok(parsed),
        Err(error) => match refused_value(&error) {
            Some(line) => {
                eprintln!("error: {line}");
                Err(ExitCode::from(2))
            }
            None => error.exit(),
        },
    }
}

/// A value refused by its parser as one line in the library's words for a setting out of
/// its range, naming the flag: `invalid setting --max-iterations = -1: must be ≥ 1`.
fn refused_value(error: &clap::Error) -> Option<String> {
    if error.kind() != ErrorKind::ValueValidation {
        return None;
    }
    let text = |kind| match error.get(kind) {
        Some(ContextValue::String(text)) => Some(text.as_str()),
        _ => None,
    };
    // The flag as clap shows it, `--max-iterations <MAX_ITERATIONS>`: its name.
    let flag = text(ContextKind::InvalidArg)?.split(' ').next()?;
    let value = text(ContextKind::InvalidValue)?;
    let reason = std::error::Error::source(error)?.to_string();
    Some(format!("invalid setting {flag} = {value}: {reason}"))
}

/// `command` and its subcommands with every option that takes a value accepting a negative
/// number as that value (clap's `allow_negative_numbers`), whatever its type, and every list
/// (`--centres -1,5`, a value with a delimiter) any value starting with `-` (clap's
/// `allow_hyphen_values`): the value's parser, not the command-line splitter, then judges it.
pub fn negative_numbers(command: Command) -> Command {
    command
        .mut_args(|arg| {
            if !arg.get_action().takes_values() {
                arg
            } else if arg.get_value_delimiter().is_some() {
                arg.allow_hyphen_values(true)
            } else {
                arg.allow_negative_numbers(true)
            }
        })
        .mut_subcommands(negative_numbers)
}

/// A whole number ≥ 0, or what is wrong with `text`; a negative one is refused as not at
/// least `min`, the smallest value of the flag. A value from 0 to `min` is the library's to
/// refuse: its check names the setting and what it counts (`at least 2 (n_min: a split
/// needs two samples)`).
fn whole_number(text: &str, min: u64) -> Result<u64, String> {
    match text.parse::<i128>() {
        Ok(value) if value < 0 => Err(format!("must be ≥ {min}")),
        Ok(value) => u64::try_from(value).map_err(|_| format!("must be at most {}", u64::MAX)),
        // `-1.5` or `-1e3`: the sign is what is wrong first.
        Err(_) => match text.parse::<f64>() {
            Ok(value) if value < 0.0 => Err(format!("must be ≥ {min}")),
            _ => Err(format!("expected a whole number ≥ {min}")),
        },
    }
}

/// A whole number as a `usize`.
fn size(text: &str, min: u64) -> Result<usize, String> {
    let value = whole_number(text, min)?;
    usize::try_from(value).map_err(|_| format!("must be at most {}", usize::MAX))
}

/// A whole number ≥ 0: steps, a horizon, an index, planning steps.
pub fn whole(text: &str) -> Result<usize, String> {
    size(text, 0)
}

/// A count, ≥ 1: of runs, trials, iterations, centres, samples per leaf. A negative one is
/// refused here; 0 by the library, which says what is counted.
pub fn count(text: &str) -> Result<usize, String> {
    size(text, 1)
}

/// The range of `--threads`, checked when the worker threads are started.
pub const THREADS: &str = "expected a number of threads from 1 to 1024";

/// A number of worker threads: a whole number (its range, [`THREADS`], is checked where the
/// threads are started).
pub fn threads(text: &str) -> Result<usize, String> {
    size(text, 0).map_err(|_| THREADS.to_string())
}

/// A seed: a whole number from 0 to 2^64 − 1.
pub fn seed(text: &str) -> Result<u64, String> {
    whole_number(text, 0)
}

/// A count, or a file name when `text` is not a number (`--samples 500`, `--samples s.csv`):
/// a number that is not a whole one ≥ 0 (`-1`, `1.5`) is refused as a count.
pub fn count_or_file(text: &str) -> Result<String, String> {
    if text.parse::<f64>().is_ok() {
        count(text)?;
    }
    Ok(text.to_string())
}

/// A finite number, or what is wrong with `text`.
fn finite(text: &str) -> Result<f64, String> {
    text.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| "expected a finite number".to_string())
}

/// A finite number ≥ 0: a ridge term, a tolerance.
pub fn non_negative(text: &str) -> Result<f64, String> {
    let value = finite(text)?;
    if value < 0.0 {
        return Err("must be ≥ 0".into());
    }
    Ok(value)
}

/// A finite number > 0: a width.
pub fn positive(text: &str) -> Result<f64, String> {
    let value = finite(text)?;
    if value <= 0.0 {
        return Err("must be > 0".into());
    }
    Ok(value)
}

/// A number in (0, 1]: a fraction of a population, a smoothing factor.
pub fn fraction(text: &str) -> Result<f64, String> {
    let value = finite(text)?;
    if !(value > 0.0 && value <= 1.0) {
        return Err("must be in (0, 1]".into());
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_out_of_range_say_the_range() {
        assert_eq!(count("3"), Ok(3));
        assert_eq!(count("+3"), Ok(3));
        assert_eq!(count("0"), Ok(0));
        assert_eq!(count("-1"), Err("must be ≥ 1".into()));
        assert_eq!(whole("0"), Ok(0));
        assert_eq!(whole("-1"), Err("must be ≥ 0".into()));
        assert_eq!(whole("-1.5"), Err("must be ≥ 0".into()));
        assert_eq!(whole("1.5"), Err("expected a whole number ≥ 0".into()));
        assert_eq!(whole("x"), Err("expected a whole number ≥ 0".into()));
        assert_eq!(seed("18446744073709551615"), Ok(u64::MAX));
        assert!(
            seed("18446744073709551616")
                .unwrap_err()
                .contains("at most")
        );
        assert!(seed("-99999999999999999999999999999999999999999").is_err());
        assert_eq!(non_negative("0"), Ok(0.0));
        assert_eq!(non_negative("-1e-9"), Err("must be ≥ 0".into()));
        assert_eq!(non_negative("nan"), Err("expected a finite number".into()));
        assert_eq!(positive("0"), Err("must be > 0".into()));
        assert_eq!(fraction("1"), Ok(1.0));
        assert_eq!(fraction("0"), Err("must be in (0, 1]".into()));
        assert_eq!(count_or_file("500"), Ok("500".into()));
        assert_eq!(count_or_file("s.csv"), Ok("s.csv".into()));
        assert_eq!(count_or_file("-1"), Err("must be ≥ 1".into()));
    }

    #[test]
    fn negative_numbers_are_values_of_every_option() {
        use clap::{Arg, ArgAction};
        let command = Command::new("t")
            .arg(Arg::new("flag").long("flag").action(ArgAction::SetTrue))
            .arg(
                Arg::new("list")
                    .long("list")
                    .value_delimiter(',')
                    .value_parser(whole)
                    .action(ArgAction::Set),
            )
            .subcommand(
                Command::new("sub").arg(
                    Arg::new("n")
                        .long("n")
                        .value_parser(count)
                        .action(ArgAction::Set),
                ),
            );
        let command = negative_numbers(command);
        let error = command
            .clone()
            .try_get_matches_from(["t", "sub", "--n", "-1"])
            .unwrap_err();
        assert_eq!(error.kind(), clap::error::ErrorKind::ValueValidation);
        assert!(error.to_string().contains("must be ≥ 1"), "{error}");
        let error = command
            .clone()
            .try_get_matches_from(["t", "--list", "-1,5"])
            .unwrap_err();
        assert_eq!(
            refused_value(&error).as_deref(),
            Some("invalid setting --list = -1: must be ≥ 0")
        );
        let matches = command
            .try_get_matches_from(["t", "--flag", "sub", "--n", "2"])
            .unwrap();
        assert!(matches.get_flag("flag"));
    }
}
