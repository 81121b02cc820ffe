//! Writing result files safely: every output is written to a temporary file
//! in the destination folder and renamed into place, so a reader never sees
//! half a file and a failed write never destroys an existing one.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why a file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("{path}: already exists (pass --force to replace it)")]
    Exists { path: PathBuf },
    #[error("{path}: refusing to overwrite an input file")]
    IsInput { path: PathBuf },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Writes `bytes` to `path` atomically (temporary file + rename). An existing
/// file is replaced only when `force` is set.
pub fn write_atomic(path: &Path, bytes: &[u8], force: bool) -> Result<(), WriteError> {
    if !force && path.exists() {
        return Err(WriteError::Exists {
            path: path.to_path_buf(),
        });
    }
    // The error names the final file, never the temporary one (tempfile's
    // own messages add "at path …/.tmpXXXX"): keep the error's kind only.
    let io = |source: std::io::Error| WriteError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::from(source.kind()),
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(io)?;
    let mut tmp = tempfile::NamedTempFile::new_in(&dir).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    // A temporary file is private (0600); a result is an ordinary file: keep
    // the mode of the file it replaces, else rw-r--r--.
    let mode = std::fs::metadata(path).map(|m| m.permissions()).ok();
    set_mode(tmp.as_file(), mode).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

#[cfg(unix)]
fn set_mode(file: &std::fs::File, keep: Option<std::fs::Permissions>) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    file.set_permissions(keep.unwrap_or_else(|| std::fs::Permissions::from_mode(0o644)))
}

#[cfg(not(unix))]
fn set_mode(_file: &std::fs::File, _keep: Option<std::fs::Permissions>) -> std::io::Result<()> {
    Ok(())
}

/// Checks that result files can be written into `dir` (creating it), so
/// that a long computation does not fail only at its end.
pub fn ensure_writable_dir(dir: &Path) -> Result<(), WriteError> {
    let io = |source: std::io::Error| WriteError::Io {
        path: dir.to_path_buf(),
        source: std::io::Error::from(source.kind()),
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    tempfile::NamedTempFile::new_in(dir).map_err(io)?;
    Ok(())
}

/// Everything that would make [`write_atomic`] of `output` fail, checked
/// before the work that computes it (issue 28: `compare` once computed for
/// 40 s, then said the picture already existed): it is one of `inputs`,
/// it exists and `force` is not given, or its folder takes no new file.
pub fn ensure_can_write(output: &Path, inputs: &[&Path], force: bool) -> Result<(), WriteError> {
    ensure_not_input(output, inputs)?;
    if !force && output.exists() {
        return Err(WriteError::Exists {
            path: output.to_path_buf(),
        });
    }
    match output.parent() {
        Some(d) if !d.as_os_str().is_empty() => ensure_writable_dir(d),
        _ => ensure_writable_dir(Path::new(".")),
    }
}

/// Refuses to write over any of `inputs` (compared after canonicalisation).
pub fn ensure_not_input(output: &Path, inputs: &[&Path]) -> Result<(), WriteError> {
    let out = match std::fs::canonicalize(output) {
        Ok(p) => p,
        Err(_) => return Ok(()), // does not exist yet, so it is no input
    };
    for input in inputs {
        if std::fs::canonicalize(input)
            .map(|p| p == out)
            .unwrap_or(false)
        {
            return Err(WriteError::IsInput {
                path: output.to_path_buf(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_is_checked_before_the_work_as_the_write_would() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("product.toml");
        std::fs::write(&input, "x").unwrap();
        let out = dir.path().join("compare.svg");
        ensure_can_write(&out, &[&input], false).unwrap();
        std::fs::write(&out, "old").unwrap();
        assert!(matches!(
            ensure_can_write(&out, &[&input], false),
            Err(WriteError::Exists { .. })
        ));
        ensure_can_write(&out, &[&input], true).unwrap();
        assert!(matches!(
            ensure_can_write(&input, &[&input], true),
            Err(WriteError::IsInput { .. })
        ));
    }

    /// sysfs is read-only even for root: a folder that exists but takes no
    /// new file, wherever the tests run as root.
    const READ_ONLY_DIR: &str = "/sys";

    #[test]
    fn a_failed_write_names_the_final_file_not_the_temporary_one() {
        let dir = Path::new(READ_ONLY_DIR);
        if tempfile::NamedTempFile::new_in(dir).is_ok() {
            eprintln!("skipped: {READ_ONLY_DIR} is writable here");
            return;
        }
        let target = dir.join("timplan-best.json");
        let err = write_atomic(&target, b"{}", false).unwrap_err().to_string();
        assert!(err.starts_with("/sys/timplan-best.json: "), "{err}");
        assert!(!err.contains(".tmp"), "{err}");
        let err = ensure_writable_dir(dir).unwrap_err().to_string();
        assert!(err.starts_with("/sys: ") && !err.contains(".tmp"), "{err}");
    }

    #[test]
    fn writes_replace_only_with_force_and_leave_ordinary_files() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("out.txt");
        write_atomic(&file, b"one", false).unwrap();
        assert!(matches!(
            write_atomic(&file, b"two", false),
            Err(WriteError::Exists { .. })
        ));
        assert_eq!(std::fs::read(&file).unwrap(), b"one");
        write_atomic(&file, b"two", true).unwrap();
        assert_eq!(std::fs::read(&file).unwrap(), b"two");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            assert_eq!(
                std::fs::metadata(&file).unwrap().permissions().mode() & 0o777,
                0o644
            );
        }
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary file is left"
        );
    }
}
