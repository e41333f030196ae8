//! Atomic output directories (`--out DIR`) and the plain CSV and JSON writers that fill them.
//!
//! All files of one run are written into a staging directory beside the target
//! (`.NAME.ctc-tmp-PID-K` in the target's parent, so renames never cross a file system) and
//! moved into place by [`OutDir::commit`]: if the target does not exist the staging directory is
//! renamed to it in one step; if it exists, each file is renamed into it (each rename atomic,
//! replacing an older file of the same name). An [`OutDir`] dropped without a commit — an
//! error anywhere in the run — removes its staging directory, so a failed run leaves no
//! half-written output.
//!
//! Two things a drop cannot cover are handled too. Every live staging directory is listed in a
//! process-wide registry, and [`remove_staging_dirs`] (called by the `ctc` binary's handler of
//! SIGINT, SIGTERM and SIGHUP) removes them all and blocks further commits; and a staging
//! directory left by a process that no longer exists (killed with SIGKILL, a power cut) is swept
//! by the next [`OutDir::create`] in the same parent directory.

use std::fmt::Write as _;
use std::fs;
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// Why an output directory could not be prepared or written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target exists and is not a directory.
    #[error("output path `{}` exists and is not a directory; choose another --out", path.display())]
    NotADirectory {
        /// The target.
        path: PathBuf,
    },
    /// The target's parent directory does not exist.
    #[error("cannot write output directory `{}`: its parent `{}` is not an existing directory; create it first", path.display(), parent.display())]
    NoParent {
        /// The target.
        path: PathBuf,
        /// Its parent.
        parent: PathBuf,
    },
    /// A directory could not be written (permissions, read-only file system, ...).
    #[error("cannot write output directory `{}`: {source}; choose a writable --out", path.display())]
    Unwritable {
        /// The directory that could not be written.
        path: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
    /// A file could not be written or moved into place.
    #[error("cannot write `{}`: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
    /// A value could not be serialized to JSON.
    #[error("cannot write `{}` as JSON: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The serializer's error.
        source: serde_json::Error,
    },
    /// A file name that is not a plain name (contains a separator or is `.`/`..`).
    #[error("internal error: output file name `{name}` is not a plain file name")]
    BadName {
        /// The name.
        name: String,
    },
}

/// An output directory being written: files go to a staging directory until [`commit`].
///
/// [`commit`]: OutDir::commit
#[derive(Debug)]
pub struct OutDir {
    target: PathBuf,
    staging: PathBuf,
    files: Vec<String>,
    committed: bool,
}

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// The staging directories of this process that are not committed or removed yet; `None` once
/// [`remove_staging_dirs`] has run (the process is about to exit: nothing may be created or
/// committed any more).
static LIVE: Mutex<Option<Vec<PathBuf>>> = Mutex::new(Some(Vec::new()));

/// The registry, also when a thread panicked while holding it (the list stays consistent: each
/// operation is a single push or retain).
fn live() -> MutexGuard<'static, Option<Vec<PathBuf>>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes every staging directory of this process that is not committed yet, and makes every
/// later [`OutDir::create`] and [`OutDir::commit`] fail (they wait while this runs, so a commit
/// is either complete before it or never happens). For a signal handler that then exits the
/// process; returns how many directories were removed.
pub fn remove_staging_dirs() -> usize {
    let mut live = live();
    let dirs = live.take().unwrap_or_default();
    for dir in &dirs {
        let _ = fs::remove_dir_all(dir);
    }
    dirs.len()
}

/// The process id in a staging directory name `.NAME.ctc-tmp-PID-K`, if `name` is one.
fn staging_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?;
    let (_, tail) = rest.rsplit_once(".ctc-tmp-")?;
    let (pid, k) = tail.split_once('-')?;
    if k.is_empty() || !k.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

/// Whether process `pid` may still be running: `false` only when it certainly is not (on Linux,
/// no `/proc/PID` while `/proc/self` exists); elsewhere every process counts as alive, so nothing
/// is swept.
fn may_be_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    if cfg!(target_os = "linux") && Path::new("/proc/self").exists() {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Removes the staging directories in `parent` left by processes that no longer exist.
/// Best effort: an entry that cannot be read or removed is left alone.
fn sweep_stale(parent: &Path) {
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(staging_pid) else {
            continue;
        };
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir && !may_be_alive(pid) {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

impl OutDir {
    /// Prepares to write the directory `target`: checks that it is (or can become) a writable
    /// directory and creates the staging directory beside it (first removing staging
    /// directories there whose process no longer exists).
    pub fn create(target: &Path) -> Result<Self, OutputError> {
        let target = if target.as_os_str().is_empty() {
            Path::new(".")
        } else {
            target
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        match fs::metadata(target) {
            Ok(m) if !m.is_dir() => {
                return Err(OutputError::NotADirectory {
                    path: target.to_owned(),
                });
            }
            Ok(_) => probe(target)?,
            Err(_) if !parent.is_dir() => {
                return Err(OutputError::NoParent {
                    path: target.to_owned(),
                    parent,
                });
            }
            Err(_) => {}
        }
        sweep_stale(&parent);
        let k = COUNTER.fetch_add(1, Ordering::Relaxed);
        let staging = parent.join(format!(".{name}.ctc-tmp-{}-{k}", std::process::id()));
        let mut live = live();
        let Some(list) = live.as_mut() else {
            return Err(interrupted(target));
        };
        // The staging directory lives in the parent; failing to create it means the target
        // cannot be written, which is what the user asked for and what the message names.
        fs::create_dir(&staging).map_err(|source| OutputError::Unwritable {
            path: target.to_owned(),
            source,
        })?;
        list.push(staging.clone());
        drop(live);
        Ok(Self {
            target: target.to_owned(),
            staging,
            files: Vec::new(),
            committed: false,
        })
    }

    /// The directory the files will end up in.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The staging path for file `name`, for writers that need a path (e.g. a plot backend).
    /// The file is registered and moved into place by [`OutDir::commit`].
    pub fn path(&mut self, name: &str) -> Result<PathBuf, OutputError> {
        if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\']) {
            return Err(OutputError::BadName {
                name: name.to_owned(),
            });
        }
        if !self.files.iter().any(|f| f == name) {
            self.files.push(name.to_owned());
        }
        Ok(self.staging.join(name))
    }

    /// Writes `bytes` as file `name`.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let path = self.path(name)?;
        fs::write(&path, bytes).map_err(|source| self.file_error(name, source))
    }

    /// Writes a CSV file: a header row and data rows, fields quoted where needed (RFC 4180).
    pub fn write_csv(&mut self, name: &str, table: &CsvTable) -> Result<(), OutputError> {
        self.write(name, table.to_csv().as_bytes())
    }

    /// Writes `value` as pretty-printed JSON.
    pub fn write_json<T: serde::Serialize + ?Sized>(
        &mut self,
        name: &str,
        value: &T,
    ) -> Result<(), OutputError> {
        let mut text = serde_json::to_vec_pretty(value).map_err(|source| OutputError::Json {
            path: self.target.join(name),
            source,
        })?;
        text.push(b'\n');
        self.write(name, &text)
    }

    /// The names of the files written so far, in order.
    pub fn files(&self) -> &[String] {
        &self.files
    }

    /// Moves every written file into the target directory and returns their final paths.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, OutputError> {
        // Held to the end: a signal handler's `remove_staging_dirs` waits for the commit.
        let mut live = live();
        let Some(list) = live.as_mut() else {
            return Err(interrupted(&self.target));
        };
        list.retain(|d| *d != self.staging);
        let finals: Vec<PathBuf> = self.files.iter().map(|f| self.target.join(f)).collect();
        if !self.target.exists() {
            fs::rename(&self.staging, &self.target).map_err(|source| OutputError::Unwritable {
                path: self.target.clone(),
                source,
            })?;
        } else {
            for (name, dest) in self.files.iter().zip(&finals) {
                fs::rename(self.staging.join(name), dest).map_err(|source| OutputError::File {
                    path: dest.clone(),
                    source,
                })?;
            }
            let _ = fs::remove_dir_all(&self.staging);
        }
        self.committed = true;
        Ok(finals)
    }

    fn file_error(&self, name: &str, source: io::Error) -> OutputError {
        OutputError::File {
            path: self.target.join(name),
            source,
        }
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            let mut live = live();
            if let Some(list) = live.as_mut() {
                list.retain(|d| *d != self.staging);
            }
            // Best effort: a staging directory we cannot remove is harmless (hidden name), and
            // swept by a later run once this process has exited.
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

/// The error of a create or commit after [`remove_staging_dirs`].
fn interrupted(target: &Path) -> OutputError {
    OutputError::Unwritable {
        path: target.to_owned(),
        source: io::Error::new(io::ErrorKind::Interrupted, "the run was interrupted"),
    }
}

/// Checks that files can be created in the existing directory `dir`.
fn probe(dir: &Path) -> Result<(), OutputError> {
    let k = COUNTER.fetch_add(1, Ordering::Relaxed);
    let path = dir.join(format!(".ctc-probe-{}-{k}", std::process::id()));
    let unwritable = |source| OutputError::Unwritable {
        path: dir.to_owned(),
        source,
    };
    let mut f = fs::File::create_new(&path).map_err(unwritable)?;
    let res = f.write_all(b"");
    drop(f);
    let _ = fs::remove_file(&path);
    res.map_err(unwritable)
}

/// A table for CSV output: named columns and rows of cells.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CsvTable {
    /// Column names.
    pub header: Vec<String>,
    /// Rows; each should have `header.len()` cells.
    pub rows: Vec<Vec<Cell>>,
}

/// One CSV cell.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A number, written with Rust's shortest round-trip formatting, e.g. `0.1`, `10.0`,
    /// `-3.1e-15` (`NaN` as an empty field).
    Num(f64),
    /// An integer.
    Int(i64),
    /// Text, quoted if it contains a comma, quote or line break.
    Text(String),
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Num(v)
    }
}
/// `None` as an empty field (a value that does not exist, e.g. the damping ratio of a neutral
/// mode).
impl From<Option<f64>> for Cell {
    fn from(v: Option<f64>) -> Self {
        Cell::Num(v.unwrap_or(f64::NAN))
    }
}
impl From<usize> for Cell {
    fn from(v: usize) -> Self {
        Cell::Int(i64::try_from(v).unwrap_or(i64::MAX))
    }
}
impl From<&str> for Cell {
    fn from(v: &str) -> Self {
        Cell::Text(v.to_owned())
    }
}
impl From<String> for Cell {
    fn from(v: String) -> Self {
        Cell::Text(v)
    }
}

impl CsvTable {
    /// An empty table with the given column names.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Self {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn push(&mut self, row: Vec<Cell>) {
        self.rows.push(row);
    }

    /// The table as CSV text, `\n` line ends.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        csv_line(&mut out, self.header.iter().map(|h| Cell::Text(h.clone())));
        for row in &self.rows {
            csv_line(&mut out, row);
        }
        out
    }
}

impl Cell {
    /// Appends the cell as CSV text to `out`: a number in Rust's shortest round-trip form
    /// (`{:?}`: `0.1`, `10.0`, `-3.1e-15`; NaN as an empty field), an integer in decimal, text
    /// quoted (quotes doubled) if it contains a comma, quote or line break.
    pub fn write_to(&self, out: &mut String) {
        match self {
            Cell::Num(v) if v.is_nan() => {}
            // `{:?}` is the shortest round-trip form, with an exponent for tiny and huge values
            // (`{}` would spell out every digit of 1e-15).
            Cell::Num(v) => {
                let _ = write!(out, "{v:?}");
            }
            Cell::Int(v) => {
                let _ = write!(out, "{v}");
            }
            Cell::Text(s) if s.contains([',', '"', '\n', '\r']) => {
                let _ = write!(out, "\"{}\"", s.replace('"', "\"\""));
            }
            Cell::Text(s) => out.push_str(s),
        }
    }
}

/// Appends one CSV line (the cells comma separated, then `\n`) to `out`: the one CSV
/// writer of the crate, used by [`CsvTable::to_csv`] and for tables streamed row by row
/// (a simulation's trajectory).
pub fn csv_line<C: std::borrow::Borrow<Cell>>(
    out: &mut String,
    cells: impl IntoIterator<Item = C>,
) {
    for (i, cell) in cells.into_iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        cell.borrow().write_to(out);
    }
    out.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn commit_renames_a_new_directory_into_place() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("run");
        let mut out = OutDir::create(&target).unwrap();
        out.write("a.txt", b"hello").unwrap();
        out.write_json("b.json", &serde_json::json!({"x": 1.5}))
            .unwrap();
        assert!(!target.exists(), "nothing appears before the commit");
        let files = out.commit().unwrap();
        assert_eq!(files, vec![target.join("a.txt"), target.join("b.json")]);
        assert_eq!(entries(&target), ["a.txt", "b.json"]);
        assert_eq!(entries(tmp.path()), ["run"], "no staging directory is left");
        let v: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(target.join("b.json")).unwrap()).unwrap();
        assert_eq!(v["x"], 1.5);
    }

    #[test]
    fn commit_into_an_existing_directory_replaces_files_of_the_same_name() {
        let tmp = tempfile::tempdir().unwrap();
        fs::write(tmp.path().join("a.txt"), "old").unwrap();
        fs::write(tmp.path().join("keep.txt"), "keep").unwrap();
        let mut out = OutDir::create(tmp.path()).unwrap();
        out.write("a.txt", b"new").unwrap();
        out.commit().unwrap();
        assert_eq!(fs::read_to_string(tmp.path().join("a.txt")).unwrap(), "new");
        assert_eq!(entries(tmp.path()), ["a.txt", "keep.txt"]);
    }

    #[test]
    fn dropping_without_commit_leaves_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let target = tmp.path().join("run");
        {
            let mut out = OutDir::create(&target).unwrap();
            out.write("a.txt", b"partial").unwrap();
        }
        assert!(entries(tmp.path()).is_empty());
    }

    #[test]
    fn bad_targets_are_clear_errors() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("f");
        fs::write(&file, "").unwrap();
        let e = OutDir::create(&file).unwrap_err().to_string();
        assert!(e.contains("is not a directory"), "{e}");
        let e = OutDir::create(&tmp.path().join("no/such/dir"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("parent") && e.contains("not an existing directory"),
            "{e}"
        );
        let e = OutDir::create(&file.join("run")).unwrap_err().to_string();
        assert!(e.contains("not an existing directory"), "{e}");
        let mut out = OutDir::create(&tmp.path().join("x")).unwrap();
        assert!(out.write("../escape", b"").is_err());
    }

    #[cfg(unix)]
    #[test]
    fn unwritable_directory_is_an_error_when_permissions_apply() {
        use std::os::unix::fs::PermissionsExt;
        let tmp = tempfile::tempdir().unwrap();
        let ro = tmp.path().join("ro");
        fs::create_dir(&ro).unwrap();
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o555)).unwrap();
        // Root ignores permission bits; the check is meaningful only when they apply.
        let enforced = fs::File::create(ro.join("t")).is_err();
        let res = OutDir::create(&ro.join("run"));
        if enforced {
            let e = res.unwrap_err().to_string();
            assert!(
                e.contains("cannot write output directory") && e.contains("ro"),
                "{e}"
            );
            let e = OutDir::create(&ro).unwrap_err().to_string();
            assert!(e.contains("cannot write output directory"), "{e}");
        }
        fs::set_permissions(&ro, fs::Permissions::from_mode(0o755)).unwrap();
    }

    #[test]
    fn csv_quotes_where_needed_and_round_trips_numbers() {
        let mut t = CsvTable::new(["speed", "label"]);
        t.push(vec![0.1.into(), "yaw, car".into()]);
        t.push(vec![Cell::Num(f64::NAN), "say \"hi\"".into()]);
        t.push(vec![3usize.into(), "roll".into()]);
        let s = t.to_csv();
        assert_eq!(
            s,
            "speed,label\n0.1,\"yaw, car\"\n,\"say \"\"hi\"\"\"\n3,roll\n"
        );
        let mut t = CsvTable::new(["v"]);
        t.push(vec![(-3.1e-15).into()]);
        t.push(vec![10.0.into()]);
        assert_eq!(t.to_csv(), "v\n-3.1e-15\n10.0\n");
        let v: f64 = s
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(v, 0.1);
    }
}
