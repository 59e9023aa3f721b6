//! One writer per rows file: `runs.csv.lock` beside `runs.csv` (and
//! `shards/K-of-N.csv.lock` beside a shard's file, so the shards of one
//! study still run side by side). A study that finds the lock held by a
//! live process is refused with the holder named (host, pid, start time);
//! a lock left by a process that no longer runs is recovered.
//!
//! The lock file is created whole and atomically: its text (a JSON line
//! naming the holder) is written to a temporary file that is then
//! hard-linked to the lock's name, which fails if the name exists, also on
//! NFS. It is removed when the writer ends (dropped), also after an error.
//!
//! **Staleness rule.** A holder on *this* host (same host name) is stale
//! when this host has rebooted since (a different Linux boot id), when its
//! pid no longer runs (`kill(pid, 0)` answers ESRCH), or when that pid is
//! another process now (a different start time in `/proc/PID/stat`, on
//! Linux). A stale lock is removed and the new writer takes it, reporting
//! the holder it replaced. Two processes that find the same stale lock
//! break it one at a time (an advisory lock on `…lock.break`, which is
//! reliable on one host) and each checks that the lock is still the stale
//! one before removing it. A holder on *another* host is never judged from
//! here: no host can tell whether a process on another host still runs.
//! The message says so and names the file to remove once that process is
//! known to be gone (after a node failure, for example). A writer whose
//! host name changes on restart (a replaced Kubernetes pod) names a stable
//! host in `SLUSHSIM_LOCK_HOST` (the shard's index): its replacement then
//! finds the old lock on "its" host, with a pid that does not run there
//! (another boot id, or another process start), and recovers it.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::StudyError;

/// Who holds a lock: the JSON line of the lock file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Holder {
    /// Host name of the writer.
    pub host: String,
    /// Its process id.
    pub pid: u32,
    /// When it took the lock, UTC (`2026-12-20T16:40:03Z`).
    pub started: String,
    /// The same time as UNIX seconds.
    pub started_unix: f64,
    /// Linux boot id of its host (empty where unknown).
    #[serde(default)]
    pub boot_id: String,
    /// Start time of its process in clock ticks after boot (Linux), to tell
    /// a reused pid from the holder.
    #[serde(default)]
    pub process_start: Option<u64>,
    /// Its command line (shortened).
    #[serde(default)]
    pub command: String,
}

impl Holder {
    /// This process, now.
    pub(crate) fn this_process() -> Holder {
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs_f64())
            .unwrap_or(0.0);
        let pid = std::process::id();
        let mut command: String = std::env::args().collect::<Vec<_>>().join(" ");
        if command.chars().count() > 200 {
            command = command.chars().take(199).collect::<String>() + "…";
        }
        Holder {
            host: host_name(),
            pid,
            started: utc_text(now),
            started_unix: now,
            boot_id: boot_id(),
            process_start: process_start(pid),
            command,
        }
    }

    /// `pid 1234 on host node7, started 2026-12-20T16:40:03Z (slushsim study …)`.
    pub fn describe(&self) -> String {
        let cmd = if self.command.is_empty() {
            String::new()
        } else {
            format!(" ({})", self.command)
        };
        format!(
            "pid {} on host {}, started {}{cmd}",
            self.pid, self.host, self.started
        )
    }

    /// Whether the holder is known to be gone (see the module docs): only
    /// ever true for a holder on this host.
    pub(crate) fn is_stale_here(&self) -> bool {
        if self.host != host_name() {
            return false;
        }
        let here = boot_id();
        if !self.boot_id.is_empty() && !here.is_empty() && self.boot_id != here {
            return true;
        }
        if !pid_alive(self.pid) {
            return true;
        }
        match (self.process_start, process_start(self.pid)) {
            (Some(then), Some(now)) => then != now,
            _ => false,
        }
    }
}

/// The host name of the staleness rule: `SLUSHSIM_LOCK_HOST` when set (a
/// stable name for a writer whose host changes when it is restarted, e.g.
/// a Kubernetes pod of an Indexed Job replaced on another node: its shard
/// index), else `gethostname` (`HOSTNAME` where that fails).
pub(crate) fn host_name() -> String {
    if let Ok(h) = std::env::var("SLUSHSIM_LOCK_HOST")
        && !h.trim().is_empty()
    {
        return h.trim().to_string();
    }
    #[cfg(unix)]
    {
        let mut buf = [0u8; 256];
        // SAFETY: the buffer is valid for its length; gethostname writes at
        // most that many bytes.
        let r = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
        if r == 0 {
            let end = buf.iter().position(|b| *b == 0).unwrap_or(buf.len());
            let s = String::from_utf8_lossy(&buf[..end]).into_owned();
            if !s.is_empty() {
                return s;
            }
        }
    }
    std::env::var("HOSTNAME")
        .or_else(|_| std::env::var("COMPUTERNAME"))
        .unwrap_or_else(|_| "unknown-host".into())
}

fn boot_id() -> String {
    std::fs::read_to_string("/proc/sys/kernel/random/boot_id")
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

/// Field 22 of `/proc/PID/stat` (Linux): the process's start time.
fn process_start(pid: u32) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // the command name (field 2) is in parentheses and may hold spaces
    let after = &s[s.rfind(')')? + 1..];
    after.split_whitespace().nth(19)?.parse().ok()
}

/// Whether process `pid` runs on this host (a process we may not signal
/// still runs; where this cannot be asked, it is taken to run).
pub(crate) fn pid_alive(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(p) = libc::pid_t::try_from(pid) else {
            return false;
        };
        // SAFETY: signal 0 only checks that the process exists.
        if unsafe { libc::kill(p, 0) } == 0 {
            return true;
        }
        std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// `YYYY-MM-DDTHH:MM:SSZ` of UNIX seconds (proleptic Gregorian, UTC).
pub(crate) fn utc_text(unix_s: f64) -> String {
    let secs = unix_s.floor() as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // civil from days (H. Hinnant's algorithm)
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// A held lock; dropping it removes the lock file (if it is still ours).
#[derive(Debug)]
pub struct WriterLock {
    path: PathBuf,
    text: String,
    /// The stale holder this lock replaced, if any.
    pub recovered: Option<Holder>,
}

/// The lock file of a rows file: `runs.csv` → `runs.csv.lock`.
pub(crate) fn lock_path(rows: &Path) -> PathBuf {
    let mut name = rows.file_name().unwrap_or_default().to_os_string();
    name.push(".lock");
    rows.with_file_name(name)
}

fn io(path: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Reads the holder of `path`; `None` when the file is gone. A file being
/// created cannot be seen half-written (see the module docs), so an
/// unreadable one is reported as such.
fn read_holder(path: &Path) -> Result<Option<(String, Holder)>, StudyError> {
    match std::fs::read_to_string(path) {
        Ok(text) => match serde_json::from_str::<Holder>(text.trim()) {
            Ok(h) => Ok(Some((text, h))),
            Err(e) => Err(StudyError::Io {
                path: path.display().to_string(),
                message: format!(
                    "this lock file does not name its holder ({e}); if no study is writing here, remove it"
                ),
            }),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(io(path, e)),
    }
}

impl WriterLock {
    /// Takes the lock of the rows file `rows` for this process, recovering
    /// a stale one; a live holder is [`StudyError::Locked`].
    pub(crate) fn acquire(rows: &Path) -> Result<WriterLock, StudyError> {
        let me = Holder::this_process();
        let path = lock_path(rows);
        let dir = path.parent().unwrap_or(Path::new("."));
        let text = serde_json::to_string(&me).map_err(|e| io(&path, e))? + "\n";
        let mut recovered = None;
        for _ in 0..5 {
            // the whole text in a temporary file first, then linked to the name
            let mut tmp = tempfile::Builder::new()
                .prefix(".lock-")
                .tempfile_in(dir)
                .map_err(|e| io(dir, e))?;
            tmp.write_all(text.as_bytes())
                .and_then(|_| tmp.flush())
                .map_err(|e| io(tmp.path(), e))?;
            match std::fs::hard_link(tmp.path(), &path) {
                Ok(()) => {
                    return Ok(WriterLock {
                        path,
                        text,
                        recovered,
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io(&path, e)),
            }
            let Some((held, holder)) = read_holder(&path)? else {
                continue; // released in between: try again
            };
            if !holder.is_stale_here() {
                return Err(locked(rows, &path, &holder));
            }
            break_stale(&path, &held)?;
            recovered = Some(holder);
        }
        Err(io(
            &path,
            "the lock changed hands five times while this process tried to take it; try again",
        ))
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Removes the stale lock `path` if it still holds `held`, one process of
/// this host at a time.
fn break_stale(path: &Path, held: &str) -> Result<(), StudyError> {
    let mut bp = path.as_os_str().to_os_string();
    bp.push(".break");
    let bp = PathBuf::from(bp);
    let guard = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&bp)
        .map_err(|e| io(&bp, e))?;
    guard.lock().map_err(|e| io(&bp, e))?;
    let still = std::fs::read_to_string(path).ok();
    if still.as_deref() == Some(held) {
        remove_if_present(path)?;
    }
    drop(guard);
    Ok(())
}

/// Removes the file `path`; one that is already gone is not an error (its
/// holder ended and removed it in between), any other failure is.
fn remove_if_present(path: &Path) -> Result<(), StudyError> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(io(path, e)),
    }
}

fn locked(rows: &Path, lock: &Path, h: &Holder) -> StudyError {
    let rule = if h.host == host_name() {
        format!(
            "that process is still running; wait for it to finish or stop it (the study resumes where it stopped){}",
            if h.pid == std::process::id() {
                " (it is this process: another study into the same directory is still open here)"
            } else {
                ""
            }
        )
    } else {
        format!(
            "it runs on another host, which this host cannot check; if that process is gone (its job ended or its node failed), remove {}",
            lock.display()
        )
    };
    StudyError::Locked {
        file: rows.display().to_string(),
        holder: h.describe(),
        rule,
    }
}

impl Drop for WriterLock {
    fn drop(&mut self) {
        // only our own lock: a lock broken as stale belongs to another now
        if std::fs::read_to_string(&self.path).ok().as_deref() == Some(self.text.as_str()) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_text_matches_known_dates() {
        assert_eq!(utc_text(0.0), "1970-01-01T00:00:00Z");
        // 2000-02-29 12:34:56 UTC (a leap day of a century leap year)
        assert_eq!(utc_text(951_827_696.0), "2000-02-29T12:34:56Z");
        assert_eq!(utc_text(1_798_761_599.5), "2026-12-31T23:59:59Z");
    }

    #[test]
    fn a_second_writer_is_refused_with_the_holder_named_and_gets_it_after_release() {
        let dir = tempfile::tempdir().unwrap();
        let rows = dir.path().join("runs.csv");
        let first = WriterLock::acquire(&rows).unwrap();
        assert!(first.recovered.is_none());
        let e = WriterLock::acquire(&rows).unwrap_err().to_string();
        let me = Holder::this_process();
        assert!(e.contains(&format!("pid {}", me.pid)), "{e}");
        assert!(e.contains(&format!("on host {}", me.host)), "{e}");
        assert!(e.contains("started 20"), "{e}");
        assert!(e.contains("still running"), "{e}");
        assert!(e.contains("runs.csv is being written"), "{e}");
        drop(first);
        assert!(!lock_path(&rows).exists());
        let again = WriterLock::acquire(&rows).unwrap();
        assert!(again.recovered.is_none());
    }

    #[test]
    fn a_lock_of_a_dead_process_is_recovered_and_one_of_another_host_is_not() {
        let dir = tempfile::tempdir().unwrap();
        let rows = dir.path().join("runs.csv");
        // a process that has exited: its pid no longer runs
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        child.wait().unwrap();
        let dead = Holder {
            pid,
            process_start: None,
            ..Holder::this_process()
        };
        std::fs::write(
            lock_path(&rows),
            serde_json::to_string(&dead).unwrap() + "\n",
        )
        .unwrap();
        let l = WriterLock::acquire(&rows).unwrap();
        assert_eq!(l.recovered.as_ref().map(|h| h.pid), Some(pid));
        drop(l);
        let other = Holder {
            host: "some-other-node".into(),
            pid: 1,
            ..Holder::this_process()
        };
        std::fs::write(
            lock_path(&rows),
            serde_json::to_string(&other).unwrap() + "\n",
        )
        .unwrap();
        let e = WriterLock::acquire(&rows).unwrap_err().to_string();
        assert!(
            e.contains("pid 1 on host some-other-node") && e.contains("another host"),
            "{e}"
        );
        assert!(e.contains("remove") && e.contains("runs.csv.lock"), "{e}");
    }

    /// The holder names this boot (Linux's boot id, read here from /proc):
    /// a live holder of this boot is not stale, the same process under
    /// another boot id (the host rebooted since) is, and its lock is
    /// recovered; a live holder's lock is refused.
    #[test]
    fn a_holder_of_another_boot_is_stale_and_one_of_this_boot_is_not() {
        let Ok(id) = std::fs::read_to_string("/proc/sys/kernel/random/boot_id") else {
            return; // not Linux: no boot id to compare
        };
        let me = Holder::this_process();
        assert_eq!(me.boot_id, id.trim());
        assert!(!me.is_stale_here(), "{me:?}");
        let dir = tempfile::tempdir().unwrap();
        let rows = dir.path().join("runs.csv");
        std::fs::write(lock_path(&rows), serde_json::to_string(&me).unwrap() + "\n").unwrap();
        let e = WriterLock::acquire(&rows).unwrap_err().to_string();
        assert!(e.contains("still running"), "{e}");
        let rebooted = Holder {
            boot_id: "00000000-0000-4000-8000-000000000000".into(),
            ..me
        };
        assert!(rebooted.is_stale_here(), "{rebooted:?}");
        std::fs::write(
            lock_path(&rows),
            serde_json::to_string(&rebooted).unwrap() + "\n",
        )
        .unwrap();
        let l = WriterLock::acquire(&rows).unwrap();
        assert_eq!(l.recovered.as_ref(), Some(&rebooted));
    }

    /// Breaking a stale lock: a lock file already gone is no error, one that
    /// cannot be removed (here a directory in its place) is, naming it.
    #[test]
    fn a_lock_gone_in_between_is_no_error_and_one_that_stays_is() {
        let dir = tempfile::tempdir().unwrap();
        let gone = dir.path().join("runs.csv.lock");
        assert!(remove_if_present(&gone).is_ok());
        std::fs::write(&gone, "x").unwrap();
        assert!(remove_if_present(&gone).is_ok() && !gone.exists());
        let stuck = dir.path().join("stuck.lock");
        std::fs::create_dir(&stuck).unwrap();
        let e = remove_if_present(&stuck).unwrap_err();
        assert!(
            matches!(&e, StudyError::Io { path, .. } if path.ends_with("stuck.lock")),
            "{e:?}"
        );
        assert!(stuck.exists());
    }

    #[test]
    fn a_reused_pid_is_not_the_holder() {
        // our own pid with another process start time: the holder has gone
        // and its pid was given to this process
        let Some(start) = process_start(std::process::id()) else {
            return; // not Linux: no start times to compare
        };
        let dir = tempfile::tempdir().unwrap();
        let rows = dir.path().join("runs.csv");
        let old = Holder {
            process_start: Some(start + 1),
            ..Holder::this_process()
        };
        std::fs::write(
            lock_path(&rows),
            serde_json::to_string(&old).unwrap() + "\n",
        )
        .unwrap();
        assert!(old.is_stale_here());
        let l = WriterLock::acquire(&rows).unwrap();
        assert!(l.recovered.is_some());
    }
}
