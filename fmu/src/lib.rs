//! Functional Mock-up Units (FMI 2.0 and 3.0; Model Exchange, Co-Simulation or both) built from
//! a derived model's C emission ([`codegen::emit_c`]): `modelDescription.xml` ([`xml`]), the
//! sources (the model's C, the FMI glue of `fmu/c/`), a binary for `x86_64-linux` compiled
//! with the system C compiler, zipped into one archive. The contract is in `docs/fmu.md`.

pub mod structure;
pub mod xml;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use codegen::derive::System;

/// The shared core of the glue: values, value references, directional derivatives, the
/// Co-Simulation integrator.
pub const CORE_H: &str = include_str!("../c/ctc_fmu_core.h");
/// The FMI 2.0 functions.
pub const FMI2_GLUE_C: &str = include_str!("../c/fmi2_glue.c");
/// The FMI 3.0 functions.
pub const FMI3_GLUE_C: &str = include_str!("../c/fmi3_glue.c");

/// The FMI version written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0 (the version most tools import).
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

impl FmiVersion {
    /// `2` or `3`.
    pub fn major(self) -> u8 {
        match self {
            FmiVersion::Fmi2 => 2,
            FmiVersion::Fmi3 => 3,
        }
    }

    /// The platform folder of the binary under `binaries/`.
    pub fn platform_dir(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "linux64",
            FmiVersion::Fmi3 => "x86_64-linux",
        }
    }
}

/// The interfaces the FMU provides.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Model Exchange only (the importer integrates).
    ModelExchange,
    /// Co-Simulation only (the embedded integrator steps).
    CoSimulation,
    /// Both in one archive.
    Both,
}

impl Kind {
    /// Whether Model Exchange is provided.
    pub fn me(self) -> bool {
        matches!(self, Kind::ModelExchange | Kind::Both)
    }
    /// Whether Co-Simulation is provided.
    pub fn cs(self) -> bool {
        matches!(self, Kind::CoSimulation | Kind::Both)
    }
    /// `me`, `cs` or `both`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::ModelExchange => "me",
            Kind::CoSimulation => "cs",
            Kind::Both => "both",
        }
    }
}

/// What to build.
#[derive(Clone, Debug)]
pub struct FmuOptions {
    /// FMI version.
    pub fmi: FmiVersion,
    /// Interfaces.
    pub kind: Kind,
    /// The model as the user named it (file or shipped name), for the header comments.
    pub source_name: String,
    /// The command that wrote the FMU, for the header comments and `generationTool`.
    pub command: String,
    /// The C compiler (default: `$CC`, else `cc`).
    pub cc: Option<PathBuf>,
    /// Build the binary (false: a source-only FMU, for the importer to compile).
    pub binary: bool,
}

/// A built FMU.
#[derive(Clone, Debug)]
pub struct Fmu {
    /// The model identifier: the model's snake-case name (`estm`), the binary's file stem.
    pub identifier: String,
    /// The zip archive.
    pub archive: Vec<u8>,
    /// The state names, in order.
    pub states: Vec<String>,
    /// The parameter names, in order.
    pub parameters: Vec<String>,
    /// The output names (the states, then the eliminated unknowns, then the named outputs).
    pub outputs: Vec<String>,
}

/// Why an FMU could not be built.
#[derive(Debug, thiserror::Error)]
pub enum FmuError {
    /// The default values do not fit the model.
    #[error("parameters: {0}")]
    Defaults(#[from] codegen::emit_c::DefaultsError),
    /// A default value is not finite.
    #[error("parameter `{0}` is not finite")]
    NotFinite(String),
    /// The C compiler could not be run.
    #[error("cannot run the C compiler `{cc}`: {source}")]
    Compiler {
        /// The compiler.
        cc: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The C compiler failed.
    #[error("the C compiler `{cc}` failed: {stderr}")]
    Compile {
        /// The compiler.
        cc: String,
        /// Its first lines of diagnostics.
        stderr: String,
    },
    /// Writing the files or the archive failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The zip writer failed.
    #[error("zip: {0}")]
    Zip(#[from] zip::result::ZipError),
    /// The XML writer failed.
    #[error("xml: {0}")]
    Xml(String),
}

/// The model's names and metadata, read from the derived system.
#[derive(Clone, Debug)]
pub struct ModelVars {
    /// The model's name as written (`Estm`).
    pub name: String,
    /// The model's doc comment.
    pub doc: String,
    /// State names.
    pub states: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// The outputs after the states: the eliminated unknowns in declaration order, then the
    /// named `output`s in source order (value references `2n + nu ..`, docs/fmu.md). Each is
    /// name, description, unit (the `[...]` ending a named output's doc).
    pub outputs: Vec<(String, String, Option<String>)>,
    /// How many of [`ModelVars::outputs`] are eliminated unknowns (the rest are named outputs).
    pub unknowns: usize,
    /// Parameters: name, doc without the unit, unit (the `[...]` ending the doc).
    pub params: Vec<(String, String, Option<String>)>,
}

impl ModelVars {
    /// The names of `sys`.
    pub fn of(sys: &System) -> Self {
        let def = &sys.lowered.def;
        let names = |d: &[codegen::ast::Decl]| d.iter().map(|d| d.name.to_string()).collect();
        ModelVars {
            name: def.name.to_string(),
            doc: def.doc.join("\n"),
            states: names(&def.states),
            inputs: names(&def.inputs),
            outputs: def
                .unknowns
                .iter()
                .map(|d| (d.name.to_string(), "eliminated unknown".to_owned(), None))
                .chain(def.outputs.iter().map(|o| {
                    let (doc, unit) = split_unit(&o.doc);
                    let doc = if doc.is_empty() {
                        "named output".to_owned()
                    } else {
                        doc
                    };
                    (o.name.to_string(), doc, unit)
                }))
                .collect(),
            unknowns: def.unknowns.len(),
            params: def
                .params
                .iter()
                .map(|d| {
                    let (doc, unit) = split_unit(&d.doc);
                    (d.name.to_string(), doc, unit)
                })
                .collect(),
        }
    }
}

/// A doc comment `description [unit]` split into its description and unit.
pub fn split_unit(doc: &str) -> (String, Option<String>) {
    let doc = doc.trim();
    if doc.ends_with(']')
        && let Some(open) = doc.rfind('[')
    {
        let unit = doc[open + 1..doc.len() - 1].trim();
        if !unit.is_empty() {
            return (doc[..open].trim_end().to_owned(), Some(unit.to_owned()));
        }
    }
    (doc.to_owned(), None)
}

/// A deterministic GUID / instantiation token for the FMU: FNV-1a (128 bit) of the model's C
/// source and the modelDescription without it, written as `{8-4-4-4-12}`.
fn guid(parts: &[&str]) -> String {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for p in parts {
        for b in p.bytes().chain(std::iter::once(0)) {
            h ^= u128::from(b);
            h = h.wrapping_mul(0x0000000001000000000000000000013B);
        }
    }
    let s = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &s[0..8],
        &s[8..12],
        &s[12..16],
        &s[16..20],
        &s[20..32]
    )
}

/// The FMU's `sources/` folder.
#[derive(Clone, Debug)]
pub struct Sources {
    /// The model identifier (the C prefix, `estm`).
    pub identifier: String,
    /// The files: name and text.
    pub files: Vec<(String, String)>,
    /// The GUID / instantiation token compiled into the glue.
    pub guid: String,
}

/// The files of the FMU's `sources/` folder.
pub fn sources(
    sys: &System,
    defaults: &[(String, f64)],
    opts: &FmuOptions,
) -> Result<Sources, FmuError> {
    if let Some((n, _)) = defaults.iter().find(|(_, v)| !v.is_finite()) {
        return Err(FmuError::NotFinite(n.clone()));
    }
    let c =
        codegen::emit_c::generate_c_with_defaults(sys, &opts.source_name, &opts.command, defaults)?;
    let p = &c.prefix;
    let u = p.to_uppercase();
    let id = guid(&[&c.header, &c.source, &format!("fmi{}", opts.fmi.major())]);
    let config = format!(
        "/* The model of this FMU for the glue (ctc_fmu_core.h). Written by `{cmd}`. */\n\
         #ifndef CTC_FMU_MODEL_H\n#define CTC_FMU_MODEL_H\n#include \"{p}.h\"\n\
         #define CTC_GUID \"{id}\"\n\
         #define CTC_N {u}_N\n#define CTC_NU {u}_NU\n#define CTC_NY {u}_NY\n#define CTC_NO {u}_NO\n\
         #define CTC_NP {u}_NP\n\
         typedef {p}_params ctc_params;\n\
         #define ctc_rhs {p}_rhs\n#define ctc_jacobian {p}_jacobian\n\
         #define ctc_input_jacobian {p}_input_jacobian\n#define ctc_outputs {p}_outputs\n\
         #define ctc_named_outputs {p}_named_outputs\n\
         #define ctc_output_jacobian {p}_output_jacobian\n\
         #define ctc_output_input_jacobian {p}_output_input_jacobian\n\
         #define ctc_validate {p}_validate\n#define ctc_require_message {p}_require_message\n\
         #define ctc_params_from_array {p}_params_from_array\n\
         #define ctc_params_to_array {p}_params_to_array\n\
         #define ctc_default_params {p}_default_params\n#endif\n",
        cmd = opts.command.replace("*/", "* /"),
    );
    let glue = match opts.fmi {
        FmiVersion::Fmi2 => ("fmi2_glue.c", FMI2_GLUE_C),
        FmiVersion::Fmi3 => ("fmi3_glue.c", FMI3_GLUE_C),
    };
    Ok(Sources {
        identifier: p.clone(),
        files: vec![
            (format!("{p}.h"), c.header),
            (format!("{p}.c"), c.source),
            ("ctc_fmu_model.h".into(), config),
            ("ctc_fmu_core.h".into(), CORE_H.into()),
            (glue.0.into(), glue.1.into()),
        ],
        guid: id,
    })
}

/// Builds the FMU of `sys` with the parameter values `defaults` (every parameter once, by DSL
/// name): the start values of the FMU's parameters.
pub fn build(sys: &System, defaults: &[(String, f64)], opts: &FmuOptions) -> Result<Fmu, FmuError> {
    let Sources {
        identifier,
        files,
        guid: id,
    } = sources(sys, defaults, opts)?;
    let vars = ModelVars::of(sys);
    let deps = structure::derivative_dependencies(sys);
    let c_files: Vec<String> = files
        .iter()
        .map(|f| f.0.clone())
        .filter(|n| n.ends_with(".c"))
        .collect();
    let values: Vec<f64> = vars
        .params
        .iter()
        .map(|(n, _, _)| {
            defaults
                .iter()
                .find(|(d, _)| d == n)
                .map(|d| d.1)
                .unwrap_or(0.0)
        })
        .collect();
    let md = xml::model_description(&xml::Description {
        vars: &vars,
        values: &values,
        deps: &deps,
        identifier: &identifier,
        guid: &id,
        fmi: opts.fmi,
        kind: opts.kind,
        tool: &opts.command,
        sources: &c_files,
    })
    .map_err(|e| FmuError::Xml(e.to_string()))?;
    let build_description = (opts.fmi == FmiVersion::Fmi3)
        .then(|| xml::build_description(&identifier, &c_files))
        .transpose()
        .map_err(|e| FmuError::Xml(e.to_string()))?;
    let binary = if opts.binary {
        Some(compile(&files, &identifier, opts)?)
    } else {
        None
    };
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let o = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    zip.start_file("modelDescription.xml", o)?;
    zip.write_all(md.as_bytes())?;
    if let Some(b) = &build_description {
        zip.start_file("sources/buildDescription.xml", o)?;
        zip.write_all(b.as_bytes())?;
    }
    for (name, text) in &files {
        zip.start_file(format!("sources/{name}"), o)?;
        zip.write_all(text.as_bytes())?;
    }
    if let Some(bin) = binary {
        zip.start_file(
            format!("binaries/{}/{identifier}.so", opts.fmi.platform_dir()),
            o.unix_permissions(0o755),
        )?;
        zip.write_all(&bin)?;
    }
    let archive = zip.finish()?.into_inner();
    let mut outputs = vars.states.clone();
    outputs.extend(vars.outputs.iter().map(|o| o.0.clone()));
    Ok(Fmu {
        identifier,
        archive,
        states: vars.states,
        parameters: vars.params.into_iter().map(|p| p.0).collect(),
        outputs,
    })
}

/// Compiles the sources into `<identifier>.so` (`-O2 -fPIC -shared`, `-std=c99`, so no
/// contraction into fused multiply-adds: the C of docs/c-code.md agrees with the Rust).
fn compile(
    files: &[(String, String)],
    identifier: &str,
    opts: &FmuOptions,
) -> Result<Vec<u8>, FmuError> {
    let dir = tempfile::tempdir()?;
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text)?;
    }
    let cc = opts
        .cc
        .clone()
        .or_else(|| std::env::var_os("CC").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("cc"));
    let so = dir.path().join(format!("{identifier}.so"));
    let mut cmd = Command::new(&cc);
    cmd.current_dir(dir.path())
        .args(["-std=c99", "-O2", "-fPIC", "-shared", "-ffp-contract=off"])
        .arg("-o")
        .arg(&so);
    for (name, _) in files.iter().filter(|f| f.0.ends_with(".c")) {
        cmd.arg(name);
    }
    cmd.arg("-lm");
    let cc_name = cc.display().to_string();
    let out = cmd.output().map_err(|source| FmuError::Compiler {
        cc: cc_name.clone(),
        source,
    })?;
    if !out.status.success() {
        let text = String::from_utf8_lossy(&out.stderr);
        let first: Vec<&str> = text.lines().take(5).collect();
        return Err(FmuError::Compile {
            cc: cc_name,
            stderr: first.join(" | "),
        });
    }
    Ok(std::fs::read(&so)?)
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, renamed.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".ctc-fmu-")
        .suffix(".tmp")
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}
