//! The one reader of the workspace's parameter files: `models/NAME.toml` and the files given
//! to `ctc --params` and `codegen c --params`.
//!
//! A parameter file is flat TOML, one `name = value` per line (SI units and radians, comments
//! allowed, an integer taken as the same `f64`). [`load`] reads one into `(name, value)`
//! pairs; [`parse`] and [`Entry::number`] are its steps for callers that check the names
//! against a model in between (`ctc::params::ParamSet`). Every failure is an error whose
//! message is one line naming the file (or other origin), the line and the fix; nothing here
//! panics, and no value is NaN or infinite.
//!
//! Depends on `toml` and `thiserror` only, so that the analysis crate, the generator binary
//! and the tests' helpers can all read parameter files the same way.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use toml::Spanned;

/// The largest parameter file [`read_bounded`] reads: 1 MiB, a thousand times the size of the
/// largest shipped one.
pub const MAX_PARAMS_FILE: u64 = 1024 * 1024;

/// Why a parameter file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The parameter file could not be read.
    #[error("cannot read parameter file `{}`: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The path is not a regular file (a directory, a device such as `/dev/zero`, a FIFO, a
    /// socket): such a "file" may never end, or block.
    #[error(
        "parameter file `{}` is not a regular file ({kind}); give the path of a TOML file",
        path.display()
    )]
    NotAFile {
        /// The path given.
        path: PathBuf,
        /// What it is instead: "a directory", "a device", ...
        kind: &'static str,
    },
    /// The file is larger than [`MAX_PARAMS_FILE`].
    #[error(
        "parameter file `{}` is larger than 1 MiB, the most a parameter file may have; give a flat TOML file of `name = value` lines",
        path.display()
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
    },
}

/// What is wrong with a parameter text (or with a value given another way, such as a
/// command-line override). `origin` is where the text came from as the messages name it, e.g.
/// ``parameter file `models/estm.toml` `` ([`file_origin`]).
#[derive(Debug, thiserror::Error)]
pub enum TextError {
    /// The text is not valid TOML.
    #[error(
        "{origin}, line {line}: TOML syntax error: {message}; write one `name = value` per line"
    )]
    Syntax {
        /// Where the text came from.
        origin: String,
        /// 1-based line of the error.
        line: usize,
        /// The parser's message, on one line.
        message: String,
    },
    /// A `[section]` or inline table: parameter files are flat.
    #[error(
        "{origin}{at} has a table `{section}`, but parameter files are flat; write `name = value` lines without `[sections]`"
    )]
    NotFlat {
        /// The table's name.
        section: String,
        /// Where the text came from.
        origin: String,
        /// `", line N"` or empty.
        at: LineNo,
    },
    /// A value that is not a number (a string, a boolean, an array, ...).
    #[error(
        "parameter `{name}` in {origin}{at} is not a number (found {found}); give a number in SI units, e.g. `{name} = 1.5`"
    )]
    NotNumeric {
        /// The parameter.
        name: String,
        /// Where it was given.
        origin: String,
        /// `", line N"` or empty.
        at: LineNo,
        /// What was found instead.
        found: String,
    },
    /// A value that is NaN or infinite.
    #[error(
        "parameter `{name}` in {origin}{at} is {value}, which is not finite; give a finite number"
    )]
    NonFinite {
        /// The parameter.
        name: String,
        /// Where it was given.
        origin: String,
        /// `", line N"` or empty.
        at: LineNo,
        /// The value.
        value: f64,
    },
}

/// Why [`load`] failed: the file could not be read, or its text is not a parameter file.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// See [`ReadError`].
    #[error(transparent)]
    Read(#[from] ReadError),
    /// See [`TextError`].
    #[error(transparent)]
    Text(#[from] TextError),
}

/// An optional 1-based line number, displayed as `", line N"` or nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LineNo(pub Option<usize>);

impl fmt::Display for LineNo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(l) => write!(f, ", line {l}"),
            None => Ok(()),
        }
    }
}

/// What a value of a parameter text is, if not a usable number.
#[derive(Clone, Debug, PartialEq)]
pub enum BadValue {
    /// A table (`[section]` or inline): the file is not flat.
    Table,
    /// Not a number; the description of what it is (e.g. `the string "1880"`).
    NotNumeric(String),
    /// A NaN or infinite number.
    NonFinite(f64),
}

/// One `name = value` entry of a parameter text. The value is checked (a finite number; an
/// integer taken as the same `f64`) but the error is kept with the entry, so that a caller can
/// first check the name (e.g. against a model's parameters) and report what it finds first.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// The name.
    pub name: String,
    /// The 1-based line of the name.
    pub line: usize,
    /// The value, or what it is instead.
    pub value: Result<f64, BadValue>,
}

impl Entry {
    /// The value, or the error that names the entry and its line in `origin`.
    pub fn number(&self, origin: &str) -> Result<f64, TextError> {
        let (name, origin, at) = (
            self.name.clone(),
            origin.to_owned(),
            LineNo(Some(self.line)),
        );
        match &self.value {
            Ok(v) => Ok(*v),
            Err(BadValue::Table) => Err(TextError::NotFlat {
                section: name,
                origin,
                at,
            }),
            Err(BadValue::NotNumeric(found)) => Err(TextError::NotNumeric {
                name,
                origin,
                at,
                found: found.clone(),
            }),
            Err(BadValue::NonFinite(value)) => Err(TextError::NonFinite {
                name,
                origin,
                at,
                value: *value,
            }),
        }
    }
}

/// The entries of the parameter text `text` (from `origin`, for the message of a syntax
/// error), sorted by name. TOML itself rejects a repeated name.
pub fn parse(text: &str, origin: &str) -> Result<Vec<Entry>, TextError> {
    let table: BTreeMap<Spanned<String>, Spanned<toml::Value>> =
        toml::from_str(text).map_err(|e| TextError::Syntax {
            origin: origin.to_owned(),
            line: e.span().map_or(1, |s| line_of(text, s.start)),
            message: one_line(e.message()),
        })?;
    Ok(table
        .into_iter()
        .map(|(key, value)| {
            let line = line_of(text, key.span().start);
            let value = match value.into_inner() {
                toml::Value::Table(_) => Err(BadValue::Table),
                // An i64 parameter value is far below 2^53 in any physical model; the cast is
                // exact there and merely rounds beyond.
                toml::Value::Integer(n) => finite(n as f64),
                toml::Value::Float(x) => finite(x),
                other => Err(BadValue::NotNumeric(describe(&other))),
            };
            Entry {
                name: key.into_inner(),
                line,
                value,
            }
        })
        .collect())
}

/// The entries of the parameter text `text` as `(name, value)` pairs, sorted by name; the
/// first bad value (by name) is the error.
pub fn pairs(text: &str, origin: &str) -> Result<Vec<(String, f64)>, TextError> {
    parse(text, origin)?
        .into_iter()
        .map(|e| {
            let v = e.number(origin)?;
            Ok((e.name, v))
        })
        .collect()
}

/// The parameter file at `path` as `(name, value)` pairs, sorted by name: [`read_bounded`],
/// then [`pairs`].
pub fn load(path: &Path) -> Result<Vec<(String, f64)>, LoadError> {
    let text = read_bounded(path)?;
    Ok(pairs(&text, &file_origin(path))?)
}

/// How messages name the parameter file at `path`: ``parameter file `PATH` ``.
pub fn file_origin(path: &Path) -> String {
    format!("parameter file `{}`", path.display())
}

/// The text of the regular file at `path`, at most [`MAX_PARAMS_FILE`] bytes. The path must be
/// a regular file, checked before it is opened, so that a FIFO cannot block.
pub fn read_bounded(path: &Path) -> Result<String, ReadError> {
    use std::io::Read as _;
    let read_error = |source| ReadError::Read {
        path: path.to_owned(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(read_error)?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile {
            path: path.to_owned(),
            kind: file_kind(&meta),
        });
    }
    if meta.len() > MAX_PARAMS_FILE {
        return Err(ReadError::TooLarge {
            path: path.to_owned(),
        });
    }
    let file = std::fs::File::open(path).map_err(read_error)?;
    // The file may have grown (or been replaced) since the check: read one byte past the cap.
    let mut bytes = Vec::new();
    file.take(MAX_PARAMS_FILE + 1)
        .read_to_end(&mut bytes)
        .map_err(read_error)?;
    if bytes.len() as u64 > MAX_PARAMS_FILE {
        return Err(ReadError::TooLarge {
            path: path.to_owned(),
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        read_error(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        ))
    })
}

/// What a non-regular file is, for [`ReadError::NotAFile`].
fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a file"
}

fn finite(v: f64) -> Result<f64, BadValue> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(BadValue::NonFinite(v))
    }
}

/// 1-based line number of byte offset `pos` in `text`.
fn line_of(text: &str, pos: usize) -> usize {
    text.as_bytes()[..pos.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn describe(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("the string {s:?}"),
        toml::Value::Boolean(b) => format!("the boolean {b}"),
        toml::Value::Datetime(d) => format!("the date {d}"),
        toml::Value::Array(_) => "an array".into(),
        toml::Value::Table(_) => "a table (the file must be flat)".into(),
        toml::Value::Integer(_) | toml::Value::Float(_) => "a number".into(),
    }
}

#[cfg(test)]
mod tests;
