//! File output shared by every stage: atomic writes (temp file + rename) so that a reader never
//! sees a half-written file and an input is never overwritten in place.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Errors from writing output files.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The output could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file that was being written.
        path: PathBuf,
        /// The underlying operating-system error.
        source: std::io::Error,
    },
    /// The output path names one of the inputs.
    #[error("refusing to overwrite input file {0}")]
    WouldOverwriteInput(PathBuf),
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed, then renamed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let err = |source| IoError::Write {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir).map_err(err)?;
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_string());
    let tmp = dir.join(format!(".{file_name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.map_err(err)
}

/// Fails when `output` resolves to the same file as any of `inputs`.
pub fn refuse_to_overwrite(output: &Path, inputs: &[&Path]) -> Result<(), IoError> {
    let out = fs::canonicalize(output).ok();
    for input in inputs {
        if let (Some(o), Ok(i)) = (&out, fs::canonicalize(input)) {
            if *o == i {
                return Err(IoError::WouldOverwriteInput(output.to_path_buf()));
            }
        }
    }
    Ok(())
}

/// `p` as an absolute path with every link and `.`/`..` resolved as far as it exists: the
/// longest existing ancestor is canonicalised and the rest appended (a `..` in the rest takes
/// off the component before it). Two paths name the same place when their resolved forms are
/// equal, and one lies inside another when its resolved form starts with the other's.
pub fn resolved_path(p: &Path) -> std::io::Result<PathBuf> {
    use std::path::Component;
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()?.join(p)
    };
    let mut existing = abs.as_path();
    let mut rest = Vec::new();
    let base = loop {
        match fs::canonicalize(existing) {
            Ok(c) => break c,
            Err(_) => match existing.parent() {
                Some(parent) => {
                    rest.push(existing.components().next_back());
                    existing = parent;
                }
                None => break existing.to_path_buf(),
            },
        }
    };
    let mut out = base;
    for c in rest.into_iter().rev().flatten() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::Normal(n) => out.push(n),
            Component::CurDir | Component::RootDir | Component::Prefix(_) => {}
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_file_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"second");
        let names: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }

    #[test]
    fn resolved_paths_follow_links_and_dots_as_far_as_they_exist() {
        let dir = tempfile::tempdir().unwrap();
        let root = fs::canonicalize(dir.path()).unwrap();
        fs::create_dir(root.join("real")).unwrap();
        std::os::unix::fs::symlink(root.join("real"), root.join("link")).unwrap();
        assert_eq!(
            resolved_path(&root.join("link/./a/../b/c")).unwrap(),
            root.join("real/b/c")
        );
        assert_eq!(resolved_path(&root.join("link/..")).unwrap(), root);
        assert_eq!(resolved_path(&root.join("x/..")).unwrap(), root);
    }

    #[test]
    fn refuses_to_overwrite_an_input() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("in.csv");
        fs::write(&p, "x").unwrap();
        assert!(refuse_to_overwrite(&p, &[&p]).is_err());
        assert!(refuse_to_overwrite(&dir.path().join("other.csv"), &[&p]).is_ok());
    }
}
