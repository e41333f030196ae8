//! Model files read while the program runs: a `.ctc` file derived at start-up by the same
//! engine as the generated code (`codegen::derive_source`), evaluated by its run-time tape
//! ([`codegen::tape::RuntimeModel`]), with every diagnostic rendered as a compiler would
//! (codespan-reporting: `file:line:col`, the source line, a caret under the span, the help).
//!
//! `include "file";` is resolved relative to the model file's directory; an include that
//! leaves that directory tree (`../` above it, an absolute path, a symbolic link pointing
//! outside) or does not exist is a diagnostic on the `include`. A diagnostic in an included
//! file is shown in that file: each file is tokenized separately, and a span knows which
//! tokenization it came from ([`proc_macro2::Span::file`]), which is mapped back to the path.

use std::path::{Component, Path, PathBuf};
use std::str::FromStr;

use codegen::derive::System;
use codegen::tape::{RequireInfo, RuntimeModel};
use codespan_reporting::diagnostic::{Diagnostic, Label};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;
use ctc_runtime::Model;
use proc_macro2::{Span, TokenStream};

/// The largest model file (and included file) read: 4 MiB, far above any real model.
pub const MAX_MODEL_FILE: u64 = 4 * 1024 * 1024;

/// Whether a model argument names a file rather than a shipped model: it ends in `.ctc` or
/// contains a path separator.
pub fn is_model_path(arg: &str) -> bool {
    arg.ends_with(".ctc") || arg.contains('/') || arg.contains(std::path::MAIN_SEPARATOR)
}

/// One source file of a model: the model file or an included one.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The path as shown in messages (the model file as given; includes joined to its
    /// directory).
    pub path: PathBuf,
    /// The text.
    pub text: String,
    /// `Span::file()` of the tokens parsed from this text, if any were.
    key: Option<String>,
}

/// A model derived from a file: the run-time model, the derived system (for code
/// generation) and the sources it was read from.
pub struct ModelFile {
    name: String,
    model: RuntimeModel,
    system: System,
    sources: Vec<SourceFile>,
}

impl std::fmt::Debug for ModelFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelFile")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

/// Why a model file could not be used. [`ModelFileError::render`] writes it for a terminal.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    /// The file cannot be read (missing, unreadable, not UTF-8).
    #[error("cannot read model file `{}`: {reason}", path.display())]
    Read {
        /// The path given.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The path is not a regular file.
    #[error("model file `{}` is {kind}, not a file; give the path of a `.ctc` model file", path.display())]
    NotAFile {
        /// The path given.
        path: PathBuf,
        /// "a directory", "a device", ...
        kind: &'static str,
    },
    /// The model has errors.
    #[error("{}", .0.render(false))]
    Diagnostics(Box<Rendered>),
}

/// Diagnostics of a model file, with the sources needed to show them.
#[derive(Debug)]
pub struct Rendered {
    /// The model file as given.
    pub file: PathBuf,
    /// The files read.
    pub sources: Vec<SourceFile>,
    /// The diagnostics.
    pub diagnostics: Vec<codegen::Diagnostic>,
}

impl ModelFileError {
    /// The error as shown on stderr: the diagnostics with source lines and carets (in colour
    /// if `color`), or the one-line message.
    pub fn render(&self, color: bool) -> String {
        match self {
            ModelFileError::Diagnostics(r) => r.render(color),
            other => format!("error: {other}\n"),
        }
    }
}

/// The `(message, help)` of a diagnostic text: codegen writes the fix after the first `; `
/// outside backticks ("… needs 3: one per state; add the missing equation"), or else after
/// the first `: ` ("`yy` is not defined: did you mean `yd`? …").
pub fn split_help(message: &str) -> (&str, Option<&str>) {
    let find = |sep: char| {
        let mut in_code = false;
        message.char_indices().find_map(|(i, c)| {
            if c == '`' {
                in_code = !in_code;
            }
            (c == sep && !in_code && message[i + 1..].starts_with(' ')).then_some(i)
        })
    };
    match find(';').or_else(|| find(':')) {
        Some(i) if !message[i + 2..].trim().is_empty() => {
            (&message[..i], Some(message[i + 2..].trim()))
        }
        _ => (message, None),
    }
}

/// A diagnostic placed in its source: what `ctc check --json` reports of each.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Located {
    /// What is wrong (the text before the help).
    pub message: String,
    /// How to fix it, if the diagnostic says.
    pub help: Option<String>,
    /// Where: `None` when the span lies in no file that was read.
    pub at: Option<Place>,
}

/// A span of a source file, 1-based lines and columns (columns count characters).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Place {
    /// The file, as shown in messages.
    pub file: PathBuf,
    /// First line and column of the span.
    pub line: usize,
    /// Its column (characters from the line start, from 1).
    pub column: usize,
    /// Last line of the span.
    pub end_line: usize,
    /// The column just after the span on `end_line`.
    pub end_column: usize,
    /// The text of the span's first line.
    pub source_line: String,
}

/// The 1-based line and column (in characters) of byte `at` of `text`, and that line's text.
fn line_col(text: &str, at: usize) -> (usize, usize, &str) {
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let end = text[at..].find('\n').map_or(text.len(), |i| at + i);
    let line = text[..at].matches('\n').count() + 1;
    (line, text[start..at].chars().count() + 1, &text[start..end])
}

impl Rendered {
    /// The diagnostics, each with its message, help and place: the same split and the same
    /// location [`Rendered::render`] shows.
    pub fn located(&self) -> Vec<Located> {
        self.diagnostics
            .iter()
            .map(|d| {
                let (message, help) = split_help(&d.message);
                let at = self.locate(d.span, d.end).map(|(k, range)| {
                    let src = &self.sources[k];
                    let (line, column, text) = line_col(&src.text, range.start);
                    let (end_line, end_column, _) = line_col(&src.text, range.end);
                    Place {
                        file: src.path.clone(),
                        line,
                        column,
                        end_line,
                        end_column,
                        source_line: text.to_owned(),
                    }
                });
                Located {
                    message: message.to_owned(),
                    help: help.map(str::to_owned),
                    at,
                }
            })
            .collect()
    }

    /// The diagnostics as a compiler shows them, then a one-line count.
    pub fn render(&self, color: bool) -> String {
        let mut files = SimpleFiles::new();
        let ids: Vec<usize> = self
            .sources
            .iter()
            .map(|s| files.add(s.path.display().to_string(), s.text.clone()))
            .collect();
        let config = term::Config::default();
        let mut out = String::new();
        for d in &self.diagnostics {
            let (message, help) = split_help(&d.message);
            let mut diag = Diagnostic::error().with_message(message);
            match self.locate(d.span, d.end) {
                Some((k, range)) => {
                    diag = diag.with_labels(vec![Label::primary(ids[k], range)]);
                }
                None => {
                    diag = diag.with_notes(vec![format!("in {}", self.file.display())]);
                }
            }
            if let Some(h) = help {
                diag = diag.with_notes(vec![format!("help: {h}")]);
            }
            out.push_str(&emit(&files, &diag, &config, color));
        }
        let n = self.diagnostics.len();
        let summary = Diagnostic::<usize>::error().with_message(format!(
            "`{}` cannot be used: {n} error{}",
            self.file.display(),
            if n == 1 { "" } else { "s" }
        ));
        out.push_str(&emit(&files, &summary, &config, color));
        out
    }

    /// The source file and byte range of a diagnostic from `span` to `end`.
    fn locate(&self, span: Span, end: Span) -> Option<(usize, std::ops::Range<usize>)> {
        let key = span.file();
        let k = self
            .sources
            .iter()
            .position(|s| s.key.as_deref() == Some(key.as_str()))?;
        let text = &self.sources[k].text;
        let start = span.byte_range().start;
        let stop = if end.file() == key {
            end.byte_range().end.max(span.byte_range().end)
        } else {
            span.byte_range().end
        };
        (start <= stop && stop <= text.len()).then_some((k, start..stop))
    }
}

/// One diagnostic rendered to a string, coloured (ANSI) or plain.
fn emit(
    files: &SimpleFiles<String, String>,
    diag: &Diagnostic<usize>,
    config: &term::Config,
    color: bool,
) -> String {
    if color {
        let mut buf = term::termcolor::Buffer::ansi();
        let styles = term::Styles::default();
        let mut w = term::StylesWriter::new(&mut buf, &styles);
        if term::emit_to_write_style(&mut w, config, files, diag).is_ok() {
            return String::from_utf8_lossy(buf.as_slice()).into_owned();
        }
    }
    term::emit_into_string(config, files, diag)
        .unwrap_or_else(|_| format!("error: {}\n", diag.message))
}

/// Reads a source file: a regular file of at most [`MAX_MODEL_FILE`] bytes of UTF-8.
fn read_source(path: &Path) -> Result<String, ModelFileError> {
    use std::io::Read as _;
    let read = |e: std::io::Error| ModelFileError::Read {
        path: path.to_owned(),
        reason: e.to_string(),
    };
    let meta = std::fs::metadata(path).map_err(read)?;
    if !meta.is_file() {
        return Err(ModelFileError::NotAFile {
            path: path.to_owned(),
            kind: if meta.is_dir() {
                "a directory"
            } else {
                "not a regular file"
            },
        });
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(read)?
        .take(MAX_MODEL_FILE + 1)
        .read_to_end(&mut bytes)
        .map_err(read)?;
    if bytes.len() as u64 > MAX_MODEL_FILE {
        return Err(ModelFileError::Read {
            path: path.to_owned(),
            reason: "larger than 4 MiB, the most a model file may have".into(),
        });
    }
    String::from_utf8(bytes).map_err(|e| ModelFileError::Read {
        path: path.to_owned(),
        reason: format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })
}

/// Where the files of a model come from: the file system (a model file) or memory (the
/// shipped sources compiled into the binary).
pub enum Fs<'a> {
    /// Files on disk.
    Disk,
    /// `(file name, text)` pairs, e.g. the shipped `models/`.
    Memory(&'a [(&'a str, &'a str)]),
}

impl Fs<'_> {
    fn read(&self, path: &Path) -> Result<String, ModelFileError> {
        match self {
            Fs::Disk => read_source(path),
            Fs::Memory(files) => files
                .iter()
                .find(|(n, _)| Path::new(n) == path.file_name().map(Path::new).unwrap_or(path))
                .map(|(_, t)| (*t).to_owned())
                .ok_or_else(|| ModelFileError::Read {
                    path: path.to_owned(),
                    reason: "no such file".into(),
                }),
        }
    }
}

/// The file an `include` names, checked to stay inside `dir` (the model file's directory).
fn include_path(dir: &Path, written: &str, fs: &Fs<'_>) -> Result<PathBuf, String> {
    let rel = Path::new(written);
    let outside = || {
        format!(
            "it is outside the directory of the model file (`{}`); an include must be a \
             relative path inside that directory tree: move or copy the file there",
            display_dir(dir)
        )
    };
    let mut depth = 0usize;
    for c in rel.components() {
        match c {
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            Component::ParentDir if depth > 0 => depth -= 1,
            Component::ParentDir | Component::RootDir | Component::Prefix(_) => {
                return Err(outside());
            }
        }
    }
    let path = dir.join(rel);
    if let Fs::Disk = fs {
        if !path.exists() {
            return Err(format!(
                "no such file `{}`; include paths are relative to the directory of the model \
                 file (`{}`)",
                path.display(),
                display_dir(dir)
            ));
        }
        // A symbolic link may still lead outside.
        let root = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        let (Ok(real), Ok(root)) = (path.canonicalize(), root.canonicalize()) else {
            return Err(format!("cannot resolve `{}`", path.display()));
        };
        if !real.starts_with(&root) {
            return Err(outside());
        }
    }
    Ok(path)
}

fn display_dir(dir: &Path) -> String {
    if dir.as_os_str().is_empty() {
        ".".into()
    } else {
        dir.display().to_string()
    }
}

/// Tokenizes `text` read from `path`, recording it in `sources`.
fn tokenize(
    path: &Path,
    text: String,
    sources: &mut Vec<SourceFile>,
) -> Result<TokenStream, (Span, String)> {
    let parsed = TokenStream::from_str(&text);
    let key = match &parsed {
        Ok(ts) => ts.clone().into_iter().next().map(|t| t.span().file()),
        Err(e) => Some(e.span().file()),
    };
    sources.push(SourceFile {
        path: path.to_owned(),
        text,
        key,
    });
    parsed.map_err(|e| {
        (
            e.span(),
            format!("this file cannot be read as model source: {e}"),
        )
    })
}

impl ModelFile {
    /// Reads, derives and compiles the model file at `path` (given as `name`).
    ///
    /// # Errors
    /// A file that cannot be read, or the model's diagnostics.
    pub fn load(path: &Path) -> Result<Self, ModelFileError> {
        Self::load_with(path, &[])
    }

    /// [`ModelFile::load`] with new values for some of the model's `const`s (`--const N=4`:
    /// one template, several sizes).
    ///
    /// # Errors
    /// As [`ModelFile::load`]; a name that is no `const` of the model is a diagnostic.
    pub fn load_with(path: &Path, consts: &[(String, f64)]) -> Result<Self, ModelFileError> {
        let text = read_source(path)?;
        Self::from_text_with(path, text, &Fs::Disk, consts)
    }

    /// Derives the model in `text`, the contents of `path`, reading includes from `fs`.
    ///
    /// # Errors
    /// The model's diagnostics (a bad include is one, on its `include`).
    pub fn from_text(path: &Path, text: String, fs: &Fs<'_>) -> Result<Self, ModelFileError> {
        Self::from_text_with(path, text, fs, &[])
    }

    /// [`ModelFile::from_text`] with new values for some of the model's `const`s.
    ///
    /// # Errors
    /// As [`ModelFile::from_text`].
    pub fn from_text_with(
        path: &Path,
        text: String,
        fs: &Fs<'_>,
        consts: &[(String, f64)],
    ) -> Result<Self, ModelFileError> {
        let mut sources = Vec::new();
        let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
        let fail = |sources: Vec<SourceFile>, diagnostics: Vec<codegen::Diagnostic>| {
            ModelFileError::Diagnostics(Box::new(Rendered {
                file: path.to_owned(),
                sources,
                diagnostics,
            }))
        };
        let tokens = match tokenize(path, text, &mut sources) {
            Ok(t) => t,
            Err((span, message)) => {
                let mut d = codegen::Diagnostics::new();
                d.error(span, message);
                return Err(fail(sources, d.list().to_vec()));
            }
        };
        let included = std::cell::RefCell::new(Vec::new());
        let mut resolve = |written: &str| -> Result<TokenStream, String> {
            let p = include_path(&dir, written, fs)?;
            let text = fs.read(&p).map_err(|e| match e {
                ModelFileError::Read { reason, .. } => reason,
                other => other.to_string(),
            })?;
            let mut srcs = included.borrow_mut();
            tokenize(&p, text, &mut srcs).map_err(|(_, m)| m)
        };
        let derived = codegen::derive_source_with(tokens, &mut resolve, consts);
        sources.extend(included.into_inner());
        match derived {
            Ok(system) => Ok(Self {
                name: path.display().to_string(),
                model: RuntimeModel::from_system(&system),
                system,
                sources,
            }),
            Err(d) => Err(fail(sources, d.list().to_vec())),
        }
    }

    /// The model file as given, the model's name on the command line and in messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The run-time model.
    pub fn model(&self) -> &dyn Model {
        &self.model
    }

    /// The number of eliminated unknowns (the first outputs; the named `output`s follow).
    pub fn unknowns(&self) -> usize {
        self.system.lowered.unknowns.len()
    }

    /// The `require` conditions, in checking order.
    pub fn requires(&self) -> &'static [RequireInfo] {
        self.model.requires()
    }

    /// The derived system (what the emitters consume).
    pub fn system(&self) -> &System {
        &self.system
    }

    /// The files read (the model file first).
    pub fn sources(&self) -> &[SourceFile] {
        &self.sources
    }

    /// `ctc check`'s summary: `FILE: model Name: N states, …, speed parameter `V``.
    pub fn summary(&self) -> String {
        let info = self.model.info();
        let plural =
            |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        format!(
            "{}: model {} is fine: {}, {}, {}, {}, {}",
            self.name,
            info.name,
            plural(info.n(), "state", "states"),
            plural(info.nu(), "input", "inputs"),
            plural(self.unknowns(), "unknown", "unknowns"),
            plural(info.np(), "parameter", "parameters"),
            match info.speed {
                Some(v) => format!("speed parameter `{v}`"),
                None => "no speed parameter".into(),
            }
        )
    }

    /// A starting parameter file: every parameter with its doc comment and the `require`s
    /// about it, its value the placeholder [`PLACEHOLDER`] (the DSL carries no values).
    pub fn params_template(&self) -> String {
        let info = self.model.info();
        let mut s = format!(
            "# Parameters of model `{}` ({}), written by `ctc params {}`.\n\
             # Replace every \"{PLACEHOLDER}\" by the value in SI units (radians for angles);\n\
             # a file with a placeholder left is refused. Use it with `--params FILE`.\n",
            info.name, self.name, self.name
        );
        for p in info.params {
            s.push('\n');
            for line in p.doc.lines().map(str::trim).filter(|l| !l.is_empty()) {
                s.push_str(&format!("# {line}\n"));
            }
            for r in self.requires().iter().filter(|r| r.param == p.name) {
                let why = if r.reason.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", r.reason)
                };
                s.push_str(&format!("# require {}{why}\n", r.condition));
            }
            s.push_str(&format!("{} = \"{PLACEHOLDER}\"\n", p.name));
        }
        s
    }
}

/// The value `ctc params FILE.ctc` writes for every parameter (the DSL has no values).
pub const PLACEHOLDER: &str = "FILL IN";

/// Why a parameter file does not fit a model file, found before the values are read.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// A placeholder of `ctc params` was left in.
    #[error(
        "parameter `{name}` in parameter file `{}`, line {line}, is still the placeholder \"{PLACEHOLDER}\" of `ctc params`; fill in its value{doc}",
        file.display()
    )]
    Placeholder {
        /// The parameter.
        name: String,
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// `" (car mass [kg])"` or empty.
        doc: String,
    },
    /// Most of the names are not the model's: the file is for another model.
    #[error(
        "parameter file `{}` is for another model: {unknown} of its {total} names ({examples}) are not parameters of model `{model}` from `{source_file}`; give this model's parameter file (`ctc params {source_file}` prints a starting one)",
        file.display()
    )]
    OtherModel {
        /// The parameter file.
        file: PathBuf,
        /// How many names are not the model's.
        unknown: usize,
        /// How many names it has.
        total: usize,
        /// Up to three of the unknown names, quoted.
        examples: String,
        /// The model's name in the source.
        model: String,
        /// The model file.
        source_file: String,
    },
}

/// Checks that the parameter file `text` (from `file`) is meant for `model` (from
/// `source_file`): no placeholder of `ctc params` left, and not mostly another model's names.
/// A file that is not flat TOML passes here; the parameter loader reports it.
pub fn check_fit(
    model: &dyn Model,
    source_file: &str,
    file: &Path,
    text: &str,
) -> Result<(), FitError> {
    let Ok(table) = toml::from_str::<
        std::collections::BTreeMap<toml::Spanned<String>, toml::Spanned<toml::Value>>,
    >(text) else {
        return Ok(());
    };
    let info = model.info();
    let line_of = |at: usize| text[..at.min(text.len())].matches('\n').count() + 1;
    // In file order (the map is sorted by name), so the first placeholder is reported first.
    let mut entries: Vec<_> = table.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    for (k, v) in entries {
        if v.get_ref().as_str() == Some(PLACEHOLDER) {
            let doc = info
                .param_index(k.get_ref())
                .map(|i| info.params[i].doc.trim())
                .filter(|d| !d.is_empty())
                .map(|d| format!(" ({d})"))
                .unwrap_or_default();
            return Err(FitError::Placeholder {
                name: k.get_ref().clone(),
                file: file.to_owned(),
                line: line_of(k.span().start),
                doc,
            });
        }
    }
    let unknown: Vec<&str> = table
        .keys()
        .map(|k| k.get_ref().as_str())
        .filter(|k| info.param_index(k).is_none())
        .collect();
    // One stray name is a typo (the loader suggests the fix); half of them is another model.
    if unknown.len() >= 2 && 2 * unknown.len() >= table.len() {
        return Err(FitError::OtherModel {
            file: file.to_owned(),
            unknown: unknown.len(),
            total: table.len(),
            examples: unknown
                .iter()
                .take(3)
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", "),
            model: info.name.to_owned(),
            source_file: source_file.to_owned(),
        });
    }
    Ok(())
}

/// Whether the mass matrix `A(p)` of `model` is singular at `p`: the parameters it depends on
/// with their values (`"m = 0, I = 0"`), or `None` if it is regular. Singular means a
/// smallest singular value at most `1e-12` times the largest (or a non-finite entry).
pub fn singular_mass(model: &dyn Model, p: &[f64]) -> Option<String> {
    let info = model.info();
    let n = info.n();
    if n == 0 {
        return None;
    }
    let mass = |p: &[f64]| {
        let mut a = vec![0.0; n * n];
        model.mass_matrix(p, &mut a);
        a
    };
    let a = mass(p);
    let regular = a.iter().all(|v| v.is_finite()) && {
        let sv = nalgebra::DMatrix::from_column_slice(n, n, &a).singular_values();
        let (lo, hi) = (sv.min(), sv.max());
        hi > 0.0 && lo > 1e-12 * hi
    };
    if regular {
        return None;
    }
    let mut q = p.to_vec();
    let names: Vec<String> = (0..p.len())
        .filter(|&i| {
            q[i] = p[i] * 1.5 + 1.0;
            let changed = mass(&q) != a;
            q[i] = p[i];
            changed
        })
        .map(|i| format!("{} = {}", info.params[i].name, p[i]))
        .collect();
    Some(if names.is_empty() {
        "no parameter (it is singular for every parameter set)".into()
    } else {
        names.join(", ")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_lines_and_characters_from_one() {
        // Guards the places of `ctc check --json`: 1-based, columns in characters (not bytes).
        let text = "ab\nçd ef\n";
        assert_eq!(line_col(text, 0), (1, 1, "ab"));
        let e = text.find('e').unwrap();
        assert_eq!(line_col(text, e), (2, 4, "çd ef"));
        assert_eq!(line_col(text, text.len()), (3, 1, ""));
    }

    #[test]
    fn model_paths_are_told_from_names() {
        assert!(is_model_path("my.ctc") && is_model_path("models/estm") && is_model_path("./x"));
        assert!(!is_model_path("estm") && !is_model_path("pacejka_stm"));
    }

    #[test]
    fn help_is_split_off_outside_backticks() {
        assert_eq!(
            split_help("unknown name `a; b`; did you mean `c`?"),
            ("unknown name `a; b`", Some("did you mean `c`?"))
        );
        assert_eq!(
            split_help("`yy` is not defined: did you mean `yd`? Otherwise declare it"),
            (
                "`yy` is not defined",
                Some("did you mean `yd`? Otherwise declare it")
            )
        );
        assert_eq!(
            split_help("needs 3: one per state; add the missing equation"),
            ("needs 3: one per state", Some("add the missing equation"))
        );
        assert_eq!(split_help("no help here"), ("no help here", None));
    }

    #[test]
    fn include_escaping_the_directory_is_refused() {
        let dir = Path::new("models");
        for bad in ["../x.ctc", "a/../../x.ctc", "/etc/passwd"] {
            let e = include_path(dir, bad, &Fs::Memory(&[])).unwrap_err();
            assert!(e.contains("outside the directory"), "{bad}: {e}");
        }
        assert!(include_path(dir, "sub/../x.ctc", &Fs::Memory(&[])).is_ok());
    }
}
