//! `cargo run -p codegen -- generate`: rewrites `generated/src` from `models/`
//! (`check` instead reports stale files and exits 1); `c FILE.ctc --out DIR [--params
//! FILE.toml]` writes the model's C (header and source, [`codegen::emit_c`]) into `DIR`;
//! `equations FILE.ctc [--latex]` prints the derived equations of motion
//! ([`codegen::equations`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

const USAGE: &str = "usage: cargo run -p codegen -- generate | check | c FILE.ctc --out DIR \
                     [--params FILE.toml] | equations FILE.ctc [--latex]";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mode = args.first().map(String::as_str);
    if mode == Some("c") {
        return match c_command(&args[1..]) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        };
    }
    if mode == Some("equations") {
        return match equations_command(&args[1..]) {
            Ok(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        };
    }
    if !matches!(mode, Some("generate" | "check")) {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    }
    let root = codegen::generate::workspace_root();
    let files = match codegen::generate::generate_all(&root) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if mode == Some("generate") {
        for f in &files {
            let path = root.join(&f.path);
            let old = std::fs::read_to_string(&path).unwrap_or_default();
            if old != f.contents {
                if let Err(e) = std::fs::write(&path, &f.contents) {
                    eprintln!("error: cannot write {}: {e}", path.display());
                    return ExitCode::from(2);
                }
                println!("wrote {}", f.path.display());
            } else {
                println!("unchanged {}", f.path.display());
            }
        }
        return ExitCode::SUCCESS;
    }
    let stale: Vec<_> = files
        .iter()
        .filter(|f| {
            std::fs::read_to_string(root.join(&f.path)).ok().as_deref() != Some(&f.contents)
        })
        .collect();
    for f in &stale {
        println!("stale: {}", f.path.display());
    }
    if stale.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// `c FILE.ctc --out DIR [--params FILE.toml]`: both files written, or neither.
fn c_command(args: &[String]) -> Result<(), String> {
    let (mut file, mut out, mut params) = (None, None, None);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |flag: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| format!("`{flag}` needs a value; {USAGE}"))
        };
        match a.as_str() {
            "--out" => out = Some(value("--out")?),
            "--params" => params = Some(value("--params")?),
            f if f.starts_with('-') => return Err(format!("unknown flag `{f}`; {USAGE}")),
            f if file.is_none() => file = Some(f.to_string()),
            f => {
                return Err(format!(
                    "unexpected argument `{f}` (one model file); {USAGE}"
                ));
            }
        }
    }
    let file = file.ok_or_else(|| format!("no model file given; {USAGE}"))?;
    let out = PathBuf::from(out.ok_or_else(|| format!("`--out DIR` is missing; {USAGE}"))?);
    let sys = derive_file(&file)?;
    let command = format!("cargo run -p codegen -- c {}", args.join(" "));
    let c = match &params {
        None => codegen::emit_c::generate_c(&sys, &file, &command),
        Some(pf) => {
            let defaults = ctc_param_file::load(Path::new(pf)).map_err(|e| e.to_string())?;
            codegen::emit_c::generate_c_with_defaults(&sys, &file, &command, &defaults)
                .map_err(|e| format!("{pf}: {e}"))?
        }
    };
    if out.exists() && !out.is_dir() {
        return Err(format!("--out {} is not a directory", out.display()));
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let files = [
        (out.join(format!("{}.h", c.prefix)), &c.header),
        (out.join(format!("{}.c", c.prefix)), &c.source),
    ];
    // Write both under temporary names first, so a failure leaves no half-written pair.
    let tmp: Vec<PathBuf> = files
        .iter()
        .map(|(p, _)| {
            p.with_extension(format!(
                "{}.tmp",
                p.extension().unwrap_or_default().to_string_lossy()
            ))
        })
        .collect();
    let cleanup = |tmp: &[PathBuf]| {
        for t in tmp {
            let _ = std::fs::remove_file(t);
        }
    };
    for ((_, text), t) in files.iter().zip(&tmp) {
        if let Err(e) = std::fs::write(t, text) {
            cleanup(&tmp);
            return Err(format!("cannot write {}: {e}", t.display()));
        }
    }
    for ((p, _), t) in files.iter().zip(&tmp) {
        if let Err(e) = std::fs::rename(t, p) {
            cleanup(&tmp);
            return Err(format!("cannot write {}: {e}", p.display()));
        }
    }
    for (p, _) in &files {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// `equations FILE.ctc [--latex]`: the model's derived equations of motion.
fn equations_command(args: &[String]) -> Result<String, String> {
    let (mut file, mut latex) = (None, false);
    for a in args {
        match a.as_str() {
            "--latex" => latex = true,
            f if f.starts_with('-') => return Err(format!("unknown flag `{f}`; {USAGE}")),
            f if file.is_none() => file = Some(f.to_string()),
            f => {
                return Err(format!(
                    "unexpected argument `{f}` (one model file); {USAGE}"
                ));
            }
        }
    }
    let file = file.ok_or_else(|| format!("no model file given; {USAGE}"))?;
    let sys = derive_file(&file)?;
    let syntax = if latex {
        codegen::equations::Syntax::Latex
    } else {
        codegen::equations::Syntax::Dsl
    };
    Ok(codegen::equations::equations(&sys, syntax))
}

/// Derives the model in `file`; errors as one text.
fn derive_file(file: &str) -> Result<codegen::derive::System, String> {
    let path = Path::new(file);
    if path.is_dir() {
        return Err(format!("{file} is a directory, not a model file"));
    }
    let ts = codegen::generate::read_tokens(path).map_err(|e| e.to_string())?;
    if !codegen::generate::defines_model(&ts) {
        return Err(format!("{file} defines no model"));
    }
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut resolve = codegen::generate::file_resolver(dir);
    codegen::derive_source(ts, &mut resolve).map_err(|d| {
        format!("{file}: the model has errors:\n{d}")
            .trim_end()
            .to_string()
    })
}
