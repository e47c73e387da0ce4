//! `-` as a file argument: standard input, for every command that reads a file.
//!
//! The readers need a file they can map or seek (Parquet is read from its footer; logs are read in
//! chunks from a memory map), so standard input is copied once into a private temporary file and
//! the `-` argument is replaced by its path before the arguments are parsed. The copy is named
//! `stdin.parquet` when the bytes start with Parquet's magic `PAR1`, else `stdin.csv` (any text
//! reader, CSV or TOML, takes it); it is removed when the command ends. Messages name it
//! `<stdin>`.
//!
//! Standard input can be read once, so a second `-` is refused (exit 2).

use super::CliError;
use std::ffi::OsString;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// What a message calls standard input.
pub const STDIN_NAME: &str = "<stdin>";

/// Path of this process's copy of standard input, once `-` was given.
static SPOOLED: OnceLock<PathBuf> = OnceLock::new();

/// The private copy of standard input; removed (with its folder) when dropped.
#[derive(Debug)]
pub struct Spool {
    /// Folder holding the copy (removed on drop).
    _dir: tempfile::TempDir,
    /// The copy itself.
    path: PathBuf,
}

impl Spool {
    /// Replaces the copy's path in `message` by [`STDIN_NAME`].
    pub fn rename_in(&self, message: &str) -> String {
        message.replace(&self.path.display().to_string(), STDIN_NAME)
    }
}

/// Whether `path` is this process's copy of standard input.
pub fn is_stdin(path: &Path) -> bool {
    SPOOLED.get().is_some_and(|p| p == path)
}

/// Where a `-` stands in one argument: the whole argument, or the value of `--flag=-`.
fn dash_position(arg: &OsString) -> Option<usize> {
    let s = arg.to_str()?;
    if s == "-" {
        return Some(0);
    }
    (s.starts_with("--") && s.ends_with("=-") && !s[2..s.len() - 2].contains('='))
        .then(|| s.len() - 1)
}

/// Copies standard input into a private file when an argument is `-`, and returns the arguments
/// with that argument replaced by the copy's path. Arguments after a bare `--` are left as they
/// are (they belong to the command, not to `ricochet`'s file arguments).
pub fn spool_args(
    args: Vec<OsString>,
    input: &mut dyn Read,
) -> Result<(Vec<OsString>, Option<Spool>), CliError> {
    let end = args.iter().position(|a| a == "--").unwrap_or(args.len());
    let dashes: Vec<usize> = (1..end)
        .filter(|&i| dash_position(&args[i]).is_some())
        .collect();
    match dashes.len() {
        0 => return Ok((args, None)),
        1 => {}
        _ => {
            return Err(CliError::input(
                "`-` (standard input) given more than once: standard input can be read once",
            ))
        }
    }
    let mut bytes = Vec::new();
    input
        .read_to_end(&mut bytes)
        .map_err(|e| CliError::input(format!("{STDIN_NAME}: cannot read standard input: {e}")))?;
    let dir = tempfile::Builder::new()
        .prefix("ricochet-stdin-")
        .tempdir()
        .map_err(|e| CliError::internal(format!("cannot make a folder for standard input: {e}")))?;
    let name = if bytes.starts_with(b"PAR1") {
        "stdin.parquet"
    } else {
        "stdin.csv"
    };
    let path = dir.path().join(name);
    let mut file = std::fs::File::create(&path)
        .map_err(|e| CliError::internal(format!("cannot copy standard input: {e}")))?;
    file.write_all(&bytes)
        .and_then(|()| file.sync_all())
        .map_err(|e| CliError::internal(format!("cannot copy standard input: {e}")))?;
    let mut args = args;
    let i = dashes[0];
    let at = dash_position(&args[i]).unwrap_or(0);
    let mut replaced = args[i].to_string_lossy()[..at].to_string().into_bytes();
    replaced.extend_from_slice(path.display().to_string().as_bytes());
    args[i] = OsString::from(String::from_utf8_lossy(&replaced).into_owned());
    let _ = SPOOLED.set(path.clone());
    Ok((args, Some(Spool { _dir: dir, path })))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn os(v: &[&str]) -> Vec<OsString> {
        v.iter().map(OsString::from).collect()
    }

    #[test]
    fn no_dash_leaves_arguments_and_input_alone() {
        let mut input: &[u8] = b"never read";
        let (args, spool) = spool_args(os(&["ricochet", "anova", "a.csv"]), &mut input).unwrap();
        assert_eq!(args, os(&["ricochet", "anova", "a.csv"]));
        assert!(spool.is_none());
        assert_eq!(input, b"never read");
    }

    #[test]
    fn dash_becomes_a_copy_of_the_input() {
        let mut input: &[u8] = b"a,b\n1,2\n";
        let (args, spool) =
            spool_args(os(&["ricochet", "anova", "-", "--y", "b"]), &mut input).unwrap();
        let spool = spool.unwrap();
        let path = PathBuf::from(&args[2]);
        assert!(path.ends_with("stdin.csv"));
        assert_eq!(std::fs::read(&path).unwrap(), b"a,b\n1,2\n");
        assert_eq!(
            spool.rename_in(&format!("{} line 2: bad", path.display())),
            "<stdin> line 2: bad"
        );
        drop(spool);
        assert!(!path.exists(), "the copy is removed with the spool");
    }

    #[test]
    fn flag_equals_dash_and_parquet_magic() {
        let mut input: &[u8] = b"PAR1....";
        let (args, _spool) =
            spool_args(os(&["ricochet", "critical-angle", "--data=-"]), &mut input).unwrap();
        let s = args[2].to_str().unwrap();
        assert!(s.starts_with("--data=/"), "{s}");
        assert!(s.ends_with("stdin.parquet"), "{s}");
    }

    #[test]
    fn two_dashes_are_refused_and_after_double_dash_ignored() {
        let mut input: &[u8] = b"x";
        let err = spool_args(
            os(&["ricochet", "audit", "-", "--published", "-"]),
            &mut input,
        )
        .unwrap_err();
        assert_eq!(err.code, crate::cmd::EXIT_INPUT);
        let (args, spool) =
            spool_args(os(&["ricochet", "sweep", "a", "--", "-"]), &mut input).unwrap();
        assert!(spool.is_none());
        assert_eq!(args[4], "-");
    }
}
