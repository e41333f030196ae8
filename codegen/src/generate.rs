//! The file-based generator: every model in `models/` to a formatted `.rs` file of the
//! `generated` crate, plus the crate's `lib.rs` with the model registry.
//!
//! Shares [`crate::expand`] with the macro; only the formatting (prettyplease) and the header
//! are added here. **Invariant:** `generated/` is written only by this module.

use crate::{Diagnostics, EmitOptions, Expansion, emit::snake_case};
use proc_macro2::{TokenStream, TokenTree};
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Why generating the model files failed: the file concerned and the cause.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// A model file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A model file is not a sequence of Rust tokens (an unclosed bracket or string).
    #[error("{}: cannot tokenize: {message}", path.display())]
    Tokenize {
        /// The file.
        path: PathBuf,
        /// The tokenizer's message.
        message: String,
    },
    /// The folder of model files could not be listed.
    #[error("cannot list {}: {source}", dir.display())]
    List {
        /// The folder.
        dir: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A model has errors.
    #[error("{}:\n{diagnostics}", path.display())]
    Model {
        /// The model file.
        path: PathBuf,
        /// The model's errors, with positions.
        diagnostics: Diagnostics,
    },
    /// The emitted code of a model could not be formatted.
    #[error("{}: {source}", path.display())]
    Format {
        /// The model file (or `generated/src/lib.rs` for the registry).
        path: PathBuf,
        /// The cause.
        source: FormatError,
    },
}

/// Why formatting emitted items failed.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The items are not a Rust file (a bug of the emitter).
    #[error("emitted code does not parse: {0}")]
    Unparsable(#[from] syn::Error),
    /// `rustfmt` could not be started.
    #[error("cannot run rustfmt ({0}); install it with `rustup component add rustfmt`")]
    Spawn(std::io::Error),
    /// Talking to `rustfmt` failed.
    #[error("rustfmt failed: {0}")]
    Io(std::io::Error),
    /// `rustfmt` refused the code.
    #[error("rustfmt rejected the generated code: {0}")]
    Rejected(String),
    /// `rustfmt` wrote something that is not UTF-8.
    #[error("rustfmt output is not UTF-8")]
    NotUtf8,
}

/// The command that rewrites the generated files.
pub const COMMAND: &str = "cargo run -p codegen -- generate";

/// The workspace root (where `models/` and `generated/` are).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("codegen lives in the workspace")
        .to_path_buf()
}

/// Reads a DSL file into tokens.
pub fn read_tokens(path: &Path) -> Result<TokenStream, GenerateError> {
    let text = std::fs::read_to_string(path).map_err(|source| GenerateError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    TokenStream::from_str(&text).map_err(|e| GenerateError::Tokenize {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Whether a token stream defines a model (rather than only shared `fn`s).
pub fn defines_model(ts: &TokenStream) -> bool {
    ts.clone()
        .into_iter()
        .any(|t| matches!(&t, TokenTree::Ident(i) if i == "model"))
}

/// A resolver for `include "file";` relative to `dir`.
pub fn file_resolver(dir: PathBuf) -> impl FnMut(&str) -> Result<TokenStream, String> {
    move |p: &str| read_tokens(&dir.join(p)).map_err(|e| e.to_string())
}

/// The expansion of one model file, or its diagnostics as text with file positions.
pub fn expand_file(
    path: &Path,
    opts: &EmitOptions,
) -> Result<(String, TokenStream), GenerateError> {
    let ts = read_tokens(path)?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut resolve = file_resolver(dir);
    let name = model_name(&ts).unwrap_or_default();
    match crate::expand(ts, &mut resolve, opts) {
        Expansion::Ok(t) => Ok((name, t)),
        Expansion::Err(diagnostics, _) => Err(GenerateError::Model {
            path: path.to_path_buf(),
            diagnostics,
        }),
    }
}

fn model_name(ts: &TokenStream) -> Option<String> {
    let toks: Vec<TokenTree> = ts.clone().into_iter().collect();
    toks.windows(2).find_map(|w| match (&w[0], &w[1]) {
        (TokenTree::Ident(k), TokenTree::Ident(n)) if k == "model" => Some(n.to_string()),
        _ => None,
    })
}

/// Formats items as a Rust source file: prettyplease, then `rustfmt` (edition 2024) so the
/// checked-in files are exactly what `cargo fmt` keeps.
pub fn format_items(tokens: TokenStream) -> Result<String, FormatError> {
    let file: syn::File = syn::parse2(tokens)?;
    rustfmt(&prettyplease::unparse(&file))
}

fn rustfmt(src: &str) -> Result<String, FormatError> {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new(std::env::var("RUSTFMT").unwrap_or_else(|_| "rustfmt".into()))
        .args(["--edition", "2024", "--emit", "stdout", "--quiet"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(FormatError::Spawn)?;
    let mut stdin = child
        .stdin
        .take()
        .ok_or_else(|| FormatError::Io(std::io::Error::other("rustfmt has no standard input")))?;
    stdin.write_all(src.as_bytes()).map_err(FormatError::Io)?;
    drop(stdin);
    let out = child.wait_with_output().map_err(FormatError::Io)?;
    if !out.status.success() {
        return Err(FormatError::Rejected(
            String::from_utf8_lossy(&out.stderr).into_owned(),
        ));
    }
    String::from_utf8(out.stdout).map_err(|_| FormatError::NotUtf8)
}

/// One generated file: where it goes and what it holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeneratedFile {
    /// Path relative to the workspace root.
    pub path: PathBuf,
    /// Full contents.
    pub contents: String,
}

/// Generates every file of `generated/src` from the models in `root/models`, in memory.
pub fn generate_all(root: &Path) -> Result<Vec<GeneratedFile>, GenerateError> {
    let models = root.join("models");
    let list_error = |source| GenerateError::List {
        dir: models.clone(),
        source,
    };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&models)
        .map_err(list_error)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ctc"))
        .collect();
    paths.sort();
    let opts = EmitOptions {
        serde_feature: true,
    };
    let mut files = Vec::new();
    let mut mods = Vec::new();
    for path in paths {
        let ts = read_tokens(&path)?;
        if !defines_model(&ts) {
            continue;
        }
        let (name, items) = expand_file(&path, &opts)?;
        let module = snake_case(&name);
        let file_name = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        let header = format!(
            "//! Generated by `{COMMAND}` from models/{file_name}; do not edit by hand.\n\n"
        );
        let code = format_items(items).map_err(|source| GenerateError::Format {
            path: path.clone(),
            source,
        })?;
        files.push(GeneratedFile {
            path: PathBuf::from(format!("generated/src/{module}.rs")),
            contents: header + &code,
        });
        let defaults = default_params_file(&models, &module);
        mods.push(Shipped {
            module,
            name,
            defaults,
        });
    }
    let lib = PathBuf::from("generated/src/lib.rs");
    let contents = lib_rs(&mods).map_err(|source| GenerateError::Format {
        path: lib.clone(),
        source,
    })?;
    files.push(GeneratedFile {
        path: lib,
        contents,
    });
    Ok(files)
}

/// One shipped model, as the registry in `lib.rs` lists it.
struct Shipped {
    /// Snake-case module name (also the model's name in the registry).
    module: String,
    /// The model's type name.
    name: String,
    /// The file name of its default parameter file in `models/`, if any.
    defaults: Option<String>,
}

/// The default parameter file of the model in module `module`: `models/<module>.toml`; a
/// variant `<base>_<variant>` without a file of its own takes the file of the longest `<base>`
/// that has one (so `estm_printed` uses `estm.toml`).
fn default_params_file(models: &Path, module: &str) -> Option<String> {
    let mut stem = module;
    loop {
        let file = format!("{stem}.toml");
        if models.join(&file).is_file() {
            return Some(file);
        }
        stem = &stem[..stem.rfind('_')?];
    }
}

fn lib_rs(mods: &[Shipped]) -> Result<String, FormatError> {
    let mut ts = TokenStream::new();
    let idents: Vec<proc_macro2::Ident> = mods
        .iter()
        .map(|m| quote::format_ident!("{}", m.module))
        .collect();
    let types: Vec<proc_macro2::Ident> = mods
        .iter()
        .map(|m| quote::format_ident!("{}", m.name))
        .collect();
    let names: Vec<&String> = mods.iter().map(|m| &m.module).collect();
    let (with_defaults, default_files): (Vec<&String>, Vec<String>) = mods
        .iter()
        .filter_map(|m| {
            let file = m.defaults.as_ref()?;
            Some((&m.module, format!("../../models/{file}")))
        })
        .unzip();
    ts.extend(quote::quote! {
        #(pub mod #idents;)*

        /// Every shipped model, by its snake-case name.
        pub static MODELS: &[(&str, &dyn ::ctc_runtime::Model)] = &[
            #((#names, &#idents::#types),)*
        ];

        /// The shipped model called `name` (snake case, e.g. `"estm"`).
        pub fn by_name(name: &str) -> ::core::option::Option<&'static dyn ::ctc_runtime::Model> {
            MODELS.iter().find(|(n, _)| *n == name).map(|(_, m)| *m)
        }

        /// The default parameter file (TOML text, `models/NAME.toml`) of each shipped model
        /// that has one, by the model's snake-case name.
        pub static DEFAULT_PARAMS: &[(&str, &str)] = &[
            #((#with_defaults, include_str!(#default_files)),)*
        ];

        /// The default parameter file (TOML text) of the shipped model called `name`, if any.
        pub fn default_params(name: &str) -> ::core::option::Option<&'static str> {
            DEFAULT_PARAMS.iter().find(|(n, _)| *n == name).map(|(_, p)| *p)
        }
    });
    let body = format_items(ts)?;
    Ok(format!(
        "//! Generated by `{COMMAND}` from models/; do not edit by hand.\n//!\n//! The shipped car-trailer models as plain Rust: each module has the model's unit struct\n//! (implementing `ctc_runtime::Model`), its `Params` and statically sized evaluation\n//! functions over nalgebra; [`DEFAULT_PARAMS`] holds their default parameter files.\n\n{body}"
    ))
}

/// A resolver for the macro: `include` paths are tried relative to `base`, then to the
/// directories of files included so far (newest first); every file read is recorded in
/// `included` (absolute paths), for rebuild tracking.
pub fn search_resolver(
    base: PathBuf,
    included: &mut Vec<PathBuf>,
) -> impl FnMut(&str) -> Result<TokenStream, String> + '_ {
    let mut dirs = vec![base];
    move |p: &str| {
        for d in dirs.iter().rev() {
            let path = d.join(p);
            if path.is_file() {
                let ts = read_tokens(&path).map_err(|e| e.to_string())?;
                let abs = path.canonicalize().unwrap_or(path.clone());
                if let Some(parent) = abs.parent() {
                    dirs.push(parent.to_path_buf());
                }
                included.push(abs);
                return Ok(ts);
            }
        }
        // No absolute paths in the message: it must read the same on every machine.
        Err(
            "no such file; `include` paths are relative to the directory of the crate's \
             Cargo.toml, then to the directory of the file that includes them"
                .to_string(),
        )
    }
}
