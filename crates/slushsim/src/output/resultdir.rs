//! A result set is written into a temporary directory next to its target
//! (`.NAME.slushsim-XXXXXX.partial`) and moved into place only when it is
//! complete: a failed or interrupted run leaves the target as it was, and a
//! new run replaces the whole set (no figure or report of an earlier run
//! survives next to new results). Dropping a [`ResultDir`] without
//! [`ResultDir::commit`] removes the temporary directory.
//!
//! An existing target is replaced only if it is a slushsim result set (or
//! empty): a directory holding anything else is refused, so `--out .` can
//! never wipe a working directory.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// Names a result set may hold (and a rolling run's `passage_K.csv`, see
/// [`is_result_file`]).
pub(crate) const RESULT_FILES: [&str; 6] = [
    "timeseries.csv",
    "summary.json",
    "figures",
    "report.html",
    "passages.csv",
    "mu_bar.tir",
];

/// Whether `name` is one of a result set's files: [`RESULT_FILES`], or a
/// rolling run's within-passage series `passage_K.csv` (K a passage index).
pub(crate) fn is_result_file(name: &str) -> bool {
    RESULT_FILES.contains(&name)
        || name
            .strip_prefix("passage_")
            .and_then(|r| r.strip_suffix(".csv"))
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
}

/// Why a result set cannot be written.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The output path exists and is not a directory; carries the path.
    #[error("the output directory {0} exists and is not a directory; choose a directory name")]
    NotADirectory(PathBuf),
    /// The output directory holds files that are not a slushsim result set, which a run would replace.
    #[error(
        "the output directory {dir} holds files that are not a slushsim result set ({names}); a run replaces its \
         whole output directory, so choose a new or empty directory, or an earlier run's directory"
    )]
    Foreign {
        /// The output directory.
        dir: PathBuf,
        /// The first foreign files' names (up to five, then how many more).
        names: String,
    },
    /// A parent of the output directory is a file.
    #[error("the output directory {dir} cannot be created: {file} is a file, not a directory")]
    BelowFile {
        /// The output directory.
        dir: PathBuf,
        /// The file in its path.
        file: PathBuf,
    },
    /// The staging directory beside the output directory cannot be created or written (or the directory cannot be inspected).
    #[error("cannot create the output directory next to {dir}: {error}")]
    Create {
        /// The output directory.
        dir: PathBuf,
        /// The operating system's error.
        error: io::Error,
    },
    /// The finished set cannot be moved into the output directory.
    #[error("cannot move the results into {dir}: {error}")]
    Commit {
        /// The output directory.
        dir: PathBuf,
        /// The operating system's error.
        error: io::Error,
    },
}

/// The temporary directory a result set is written into.
#[derive(Debug)]
pub struct ResultDir {
    target: PathBuf,
    tmp: tempfile::TempDir,
}

/// Whether `dir` holds nothing but the files of a result set.
pub(crate) fn is_result_set(dir: &Path) -> io::Result<Result<(), Vec<String>>> {
    let mut foreign = Vec::new();
    for e in fs::read_dir(dir)? {
        let name = e?.file_name().to_string_lossy().into_owned();
        if !is_result_file(&name) {
            foreign.push(name);
        }
    }
    foreign.sort();
    Ok(if foreign.is_empty() {
        Ok(())
    } else {
        Err(foreign)
    })
}

fn parent_of(target: &Path) -> PathBuf {
    target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

impl ResultDir {
    /// Checks `target` and creates the temporary directory next to it
    /// (creating the parents), which proves it can be written, before any
    /// work is done.
    pub fn prepare(target: &Path) -> Result<Self, OutputError> {
        if target.exists() {
            if !target.is_dir() {
                return Err(OutputError::NotADirectory(target.to_path_buf()));
            }
            let check = is_result_set(target).map_err(|error| OutputError::Create {
                dir: target.to_path_buf(),
                error,
            })?;
            if let Err(names) = check {
                let mut shown: Vec<String> = names.iter().take(5).cloned().collect();
                if names.len() > 5 {
                    shown.push(format!("and {} more", names.len() - 5));
                }
                return Err(OutputError::Foreign {
                    dir: target.to_path_buf(),
                    names: shown.join(", "),
                });
            }
        }
        let parent = parent_of(target);
        if let Some(file) = parent.ancestors().find(|a| a.is_file()) {
            return Err(OutputError::BelowFile {
                dir: target.to_path_buf(),
                file: file.to_path_buf(),
            });
        }
        let create = |error| OutputError::Create {
            dir: target.to_path_buf(),
            error,
        };
        fs::create_dir_all(&parent).map_err(create)?;
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "results".into());
        let tmp = tempfile::Builder::new()
            .prefix(&format!(".{name}.slushsim-"))
            .suffix(".partial")
            .tempdir_in(&parent)
            .map_err(create)?;
        Ok(ResultDir {
            target: target.to_path_buf(),
            tmp,
        })
    }

    /// Where to write the files of the set.
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// The final directory.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Free bytes on the file system of the target, if known.
    pub fn free_bytes(&self) -> Option<u64> {
        free_bytes(self.tmp.path())
    }

    /// Moves the complete set into place, replacing an earlier set.
    pub fn commit(self) -> Result<(), OutputError> {
        let commit = |error| OutputError::Commit {
            dir: self.target.clone(),
            error,
        };
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            // tempfile creates 0700; results are ordinary directories
            fs::set_permissions(self.tmp.path(), fs::Permissions::from_mode(0o755))
                .map_err(commit)?;
        }
        let tmp = self.tmp.path().to_path_buf();
        if self.target.exists() {
            let mut old = tmp.clone().into_os_string();
            old.push(".old");
            let old = PathBuf::from(old);
            fs::rename(&self.target, &old).map_err(commit)?;
            if let Err(e) = fs::rename(&tmp, &self.target) {
                let _ = fs::rename(&old, &self.target);
                return Err(commit(e));
            }
            let _ = fs::remove_dir_all(&old);
        } else {
            fs::rename(&tmp, &self.target).map_err(commit)?;
        }
        // the directory now lives under its final name; nothing to remove
        let _ = self.tmp.keep();
        Ok(())
    }
}

/// Free bytes for an unprivileged user on the file system holding `path`.
pub fn free_bytes(path: &Path) -> Option<u64> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = std::ffi::CString::new(path.as_os_str().as_bytes()).ok()?;
        let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
        // SAFETY: `c` is a valid NUL-terminated path and `st` a valid out-pointer.
        let r = unsafe { libc::statvfs(c.as_ptr(), &mut st) };
        if r != 0 {
            return None;
        }
        Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_replaces_the_whole_earlier_set_and_foreign_dirs_are_refused() {
        let base = tempfile::tempdir().unwrap();
        let target = base.path().join("out");
        fs::create_dir_all(target.join("figures")).unwrap();
        fs::write(target.join("report.html"), "old").unwrap();
        let d = ResultDir::prepare(&target).unwrap();
        fs::write(d.path().join("summary.json"), "{}").unwrap();
        d.commit().unwrap();
        let mut names: Vec<_> = fs::read_dir(&target)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        assert_eq!(names, ["summary.json"]);
        assert_eq!(
            fs::read_dir(base.path()).unwrap().count(),
            1,
            "no temporary left"
        );
        fs::write(target.join("notes.txt"), "mine").unwrap();
        let e = ResultDir::prepare(&target).unwrap_err().to_string();
        assert!(e.contains("notes.txt"), "{e}");
        // dropped without commit: the temporary goes, the target stays
        let other = base.path().join("new");
        drop(ResultDir::prepare(&other).unwrap());
        assert!(!other.exists());
        assert_eq!(fs::read_dir(base.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_rolling_runs_files_belong_to_a_result_set_and_lookalikes_do_not() {
        for ok in [
            "passage_0.csv",
            "passage_98.csv",
            "mu_bar.tir",
            "passages.csv",
        ] {
            assert!(is_result_file(ok), "{ok}");
        }
        for no in [
            "passage_.csv",
            "passage_x.csv",
            "passage_1.csv.bak",
            "notes.txt",
        ] {
            assert!(!is_result_file(no), "{no}");
        }
    }
}
