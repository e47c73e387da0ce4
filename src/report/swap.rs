//! The file-system moves the report writer is built from: swapping two folders in one step
//! (Linux `renameat2(RENAME_EXCHANGE)`), renaming without replacing (`RENAME_NOREPLACE`),
//! telling whether a process is alive, and finding special files (FIFOs, sockets, devices) in a
//! folder without following links. It owns no policy: `folder.rs` decides what to move where.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

#[cfg(target_os = "linux")]
fn renameat2(from: &Path, to: &Path, flags: libc::c_uint) -> io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| {
        CString::new(p.as_os_str().as_bytes())
            .map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "a NUL byte in the path"))
    };
    let (f, t) = (c(from)?, c(to)?);
    // SAFETY: both arguments are valid NUL-terminated strings that outlive the call, and
    // AT_FDCWD makes them relative to the working folder as `rename` would.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            f.as_ptr(),
            libc::AT_FDCWD,
            t.as_ptr(),
            flags,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

/// Whether an error means the file system or kernel has no `renameat2` flag for this.
#[cfg(target_os = "linux")]
fn unsupported(e: &io::Error) -> bool {
    matches!(e.raw_os_error(), Some(libc::EINVAL) | Some(libc::ENOSYS))
}

/// Puts the folder `new` in the place of the existing folder `target` and returns where the
/// previous `target` now is: `old` (or, if that last rename failed, `new`'s path). On Linux
/// this is one `renameat2(RENAME_EXCHANGE)`, so at every instant `target` names one whole
/// folder; elsewhere, or on a file system without the flag, `target` is moved to `old` and `new`
/// into its place (a short window in which `target` is missing). On an error nothing has moved.
pub(super) fn exchange(new: &Path, target: &Path, old: &Path) -> io::Result<PathBuf> {
    #[cfg(target_os = "linux")]
    match renameat2(new, target, libc::RENAME_EXCHANGE) {
        Ok(()) => {
            return Ok(match rename_noreplace(new, old) {
                Ok(()) => old.to_path_buf(),
                Err(_) => new.to_path_buf(),
            })
        }
        Err(e) if !unsupported(&e) => return Err(e),
        Err(_) => {}
    }
    rename_noreplace(target, old)?;
    if let Err(e) = rename_noreplace(new, target) {
        let _ = fs::rename(old, target);
        return Err(e);
    }
    Ok(old.to_path_buf())
}

/// Renames `from` to `to`, failing (`AlreadyExists`) rather than replacing anything at `to`.
pub(super) fn rename_noreplace(from: &Path, to: &Path) -> io::Result<()> {
    #[cfg(target_os = "linux")]
    match renameat2(from, to, libc::RENAME_NOREPLACE) {
        Ok(()) => return Ok(()),
        Err(e) if !unsupported(&e) => return Err(e),
        Err(_) => {}
    }
    if fs::symlink_metadata(to).is_ok() {
        return Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            format!("{} exists", to.display()),
        ));
    }
    fs::rename(from, to)
}

/// Whether a process with this id may be running (a process we may not signal counts as
/// running: only a pid that names no process is dead).
pub(super) fn pid_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(p) = libc::pid_t::try_from(pid) else {
            return false;
        };
        if p <= 0 {
            return true;
        }
        // SAFETY: signal 0 only checks whether the process exists and may be signalled.
        let r = unsafe { libc::kill(p, 0) };
        r == 0 || io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// What kind of special file `t` is, if it is one (a FIFO, socket or device).
pub(super) fn special_kind(t: &fs::FileType) -> Option<&'static str> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if t.is_socket() {
            return Some("a socket");
        }
        if t.is_block_device() || t.is_char_device() {
            return Some("a device");
        }
    }
    let _ = t;
    None
}

/// The first special file under `dir` (the folder itself not included), looking into
/// sub-folders but never through a link.
pub(super) fn find_special(dir: &Path) -> io::Result<Option<(PathBuf, &'static str)>> {
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d)? {
            let entry = entry?;
            let t = entry.file_type()?;
            if let Some(kind) = special_kind(&t) {
                return Ok(Some((entry.path(), kind)));
            }
            if t.is_dir() {
                stack.push(entry.path());
            }
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exchange_swaps_two_folders() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a"), d.path().join("b"));
        fs::create_dir(&a).unwrap();
        fs::create_dir(&b).unwrap();
        fs::write(a.join("new"), "n").unwrap();
        fs::write(b.join("old"), "o").unwrap();
        let old = d.path().join("old");
        assert_eq!(exchange(&a, &b, &old).unwrap(), old);
        assert!(b.join("new").is_file() && old.join("old").is_file());
        assert!(!a.exists());
    }

    #[test]
    fn rename_noreplace_never_replaces() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a"), d.path().join("b"));
        fs::write(&a, "a").unwrap();
        fs::write(&b, "b").unwrap();
        let e = rename_noreplace(&a, &b).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::AlreadyExists);
        assert_eq!(fs::read_to_string(&b).unwrap(), "b");
        rename_noreplace(&a, &d.path().join("c")).unwrap();
        assert!(!a.exists());
    }

    #[test]
    fn own_pid_is_alive_and_an_impossible_one_is_not() {
        assert!(pid_alive(std::process::id()));
        // Above Linux's largest pid_max (2^22): no process has it.
        assert!(!pid_alive(4_194_305));
    }

    #[cfg(unix)]
    #[test]
    fn special_files_are_found_without_following_links() {
        let d = tempfile::tempdir().unwrap();
        let sub = d.path().join("sub");
        fs::create_dir(&sub).unwrap();
        assert_eq!(find_special(d.path()).unwrap(), None);
        // A link to /dev is not followed (it would lead to devices).
        std::os::unix::fs::symlink("/dev", sub.join("dev")).unwrap();
        assert_eq!(find_special(d.path()).unwrap(), None);
        let fifo = sub.join("p");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid path string; mkfifo only creates the node.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let (p, kind) = find_special(d.path()).unwrap().unwrap();
        assert_eq!(p, fifo);
        assert!(kind.contains("FIFO"));
    }
}
