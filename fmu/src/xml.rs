//! `modelDescription.xml` (FMI 2.0 and 3.0) and FMI 3's `sources/buildDescription.xml`,
//! written with quick-xml's writer (escaping and nesting by the writer, never by string
//! concatenation).
//!
//! Variables and value references (docs/fmu.md): the states `0..n` (outputs, start 0), their
//! derivatives `n..2n`, the inputs (start 0), the outputs (the eliminated unknowns, then the
//! model's named `output`s), the parameters (tunable, start = the FMU's parameter values) and, in FMI 3, the time.

use std::collections::BTreeSet;

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};

use crate::{FmiVersion, Kind, ModelVars};

/// What `modelDescription.xml` describes.
pub struct Description<'a> {
    /// The model's names.
    pub vars: &'a ModelVars,
    /// The parameters' start values, in parameter order.
    pub values: &'a [f64],
    /// [`crate::structure::derivative_dependencies`].
    pub deps: &'a [Vec<usize>],
    /// The model identifier.
    pub identifier: &'a str,
    /// The GUID (FMI 2) / instantiation token (FMI 3).
    pub guid: &'a str,
    /// The FMI version.
    pub fmi: FmiVersion,
    /// The interfaces.
    pub kind: Kind,
    /// `generationTool`.
    pub tool: &'a str,
    /// The C sources to compile (FMI 2 lists them in `SourceFiles`).
    pub sources: &'a [String],
}

type W = Writer<Vec<u8>>;
type R = std::io::Result<()>;

/// A number as XML writes it: the shortest text that reads back as the same `f64`.
fn num(v: f64) -> String {
    let s = format!("{v:?}");
    s.strip_suffix(".0").map(str::to_owned).unwrap_or(s)
}

/// The first paragraph of a doc comment, on one line.
fn first_paragraph(doc: &str) -> String {
    doc.split("\n\n")
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// Writes `modelDescription.xml`.
pub fn model_description(d: &Description<'_>) -> std::io::Result<String> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let v = d.vars;
    let description = first_paragraph(&v.doc);
    let fmi2 = d.fmi == FmiVersion::Fmi2;
    let root = w
        .create_element("fmiModelDescription")
        .with_attribute(("fmiVersion", if fmi2 { "2.0" } else { "3.0" }))
        .with_attribute(("modelName", v.name.as_str()))
        .with_attribute((if fmi2 { "guid" } else { "instantiationToken" }, d.guid))
        .with_attribute(("description", description.as_str()))
        .with_attribute((
            "generationTool",
            format!("ctc-dynamics ({})", d.tool).as_str(),
        ))
        .with_attribute(("variableNamingConvention", "flat"));
    let root = if fmi2 {
        root.with_attribute(("numberOfEventIndicators", "0"))
    } else {
        root
    };
    root.write_inner_content(|w| {
        if fmi2 {
            fmi2_body(w, d)
        } else {
            fmi3_body(w, d)
        }
    })?;
    Ok(String::from_utf8(w.into_inner()).expect("the XML writer writes UTF-8"))
}

/// The distinct parameter units, sorted.
fn units(v: &ModelVars) -> BTreeSet<&str> {
    v.params
        .iter()
        .filter_map(|p| p.2.as_deref())
        .chain(v.outputs.iter().filter_map(|o| o.2.as_deref()))
        .collect()
}

fn unit_definitions(w: &mut W, v: &ModelVars) -> R {
    let units = units(v);
    if units.is_empty() {
        return Ok(());
    }
    w.create_element("UnitDefinitions")
        .write_inner_content(|w| {
            for u in &units {
                w.create_element("Unit")
                    .with_attribute(("name", *u))
                    .write_empty()?;
            }
            Ok(())
        })?;
    Ok(())
}

fn default_experiment(w: &mut W) -> R {
    w.create_element("DefaultExperiment")
        .with_attribute(("startTime", "0"))
        .with_attribute(("stopTime", "10"))
        .with_attribute(("tolerance", "1e-08"))
        .with_attribute(("stepSize", "0.01"))
        .write_empty()?;
    Ok(())
}

/// The space-separated list of 1-based indices (FMI 2) or value references (FMI 3).
fn list(items: impl IntoIterator<Item = usize>) -> String {
    items
        .into_iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// One model variable of either standard, in value-reference order (its position).
struct Var {
    name: String,
    description: Option<String>,
    causality: &'static str,
    variability: &'static str,
    initial: Option<&'static str>,
    /// `start`, `derivative`, `unit`: on FMI 2's inner `<Real>`, on FMI 3's `<Float64>`.
    real: Vec<(&'static str, String)>,
}

/// The variables of both standards (docs/fmu.md's value references): states, their
/// derivatives, inputs, outputs, parameters. A derivative names its state by 1-based index in
/// FMI 2 (`index_base = 1`) and by value reference in FMI 3 (`index_base = 0`).
fn model_variables(d: &Description<'_>, index_base: usize) -> Vec<Var> {
    let v = d.vars;
    let var = |name: &str, description: Option<&str>, causality, initial, real| Var {
        name: name.to_owned(),
        description: description.map(str::to_owned),
        causality,
        variability: "continuous",
        initial,
        real,
    };
    let zero = || vec![("start", "0".to_owned())];
    let mut out: Vec<Var> = Vec::new();
    for s in &v.states {
        out.push(var(s, Some("state"), "output", Some("exact"), zero()));
    }
    for (k, s) in v.states.iter().enumerate() {
        let der = vec![("derivative", (k + index_base).to_string())];
        out.push(var(
            &format!("der({s})"),
            None,
            "local",
            Some("calculated"),
            der,
        ));
    }
    for s in &v.inputs {
        out.push(var(s, Some("input"), "input", None, zero()));
    }
    for (name, doc, unit) in &v.outputs {
        let real = unit.iter().map(|u| ("unit", u.clone())).collect();
        let desc = first_paragraph(doc);
        out.push(var(name, Some(&desc), "output", Some("calculated"), real));
    }
    for ((name, doc, unit), value) in v.params.iter().zip(d.values) {
        let mut real = vec![("start", num(*value))];
        real.extend(unit.iter().map(|u| ("unit", u.clone())));
        let desc = (!doc.is_empty()).then(|| first_paragraph(doc));
        out.push(Var {
            variability: "tunable",
            ..var(name, desc.as_deref(), "parameter", Some("exact"), real)
        });
    }
    out
}

/// The attributes every variable element opens with, value reference `vr`.
fn var_attributes(var: &Var, vr: usize) -> Vec<(&'static str, String)> {
    let mut a = vec![
        ("name", var.name.clone()),
        ("valueReference", vr.to_string()),
    ];
    a.extend(var.description.iter().map(|d| ("description", d.clone())));
    a.push(("causality", var.causality.to_owned()));
    a.push(("variability", var.variability.to_owned()));
    a.extend(var.initial.iter().map(|i| ("initial", (*i).to_owned())));
    a
}

/// `<ModelExchange>` and `<CoSimulation>` of FMI 2 (capabilities, source files).
fn fmi2_interfaces(w: &mut W, d: &Description<'_>) -> R {
    let source_files = |w: &mut W| -> R {
        w.create_element("SourceFiles").write_inner_content(|w| {
            for s in d.sources {
                w.create_element("File")
                    .with_attribute(("name", s.as_str()))
                    .write_empty()?;
            }
            Ok(())
        })?;
        Ok(())
    };
    if d.kind.me() {
        w.create_element("ModelExchange")
            .with_attribute(("modelIdentifier", d.identifier))
            .with_attribute(("providesDirectionalDerivative", "true"))
            .with_attribute(("canGetAndSetFMUstate", "true"))
            .with_attribute(("canSerializeFMUstate", "true"))
            .write_inner_content(source_files)?;
    }
    if d.kind.cs() {
        w.create_element("CoSimulation")
            .with_attribute(("modelIdentifier", d.identifier))
            .with_attribute(("canHandleVariableCommunicationStepSize", "true"))
            .with_attribute(("providesDirectionalDerivative", "true"))
            .with_attribute(("canGetAndSetFMUstate", "true"))
            .with_attribute(("canSerializeFMUstate", "true"))
            .write_inner_content(source_files)?;
    }
    Ok(())
}

/// An empty element `<tag key="value" dependencies="deps"/>` of a `<ModelStructure>` (the
/// dependencies only when given).
fn structure_item(w: &mut W, tag: &str, key: &str, value: usize, deps: Option<String>) -> R {
    let e = w
        .create_element(tag)
        .with_attribute((key, value.to_string().as_str()));
    match deps {
        Some(d) => e
            .with_attribute(("dependencies", d.as_str()))
            .write_empty()?,
        None => e.write_empty()?,
    };
    Ok(())
}

/// FMI 2's `<ModelStructure>`: outputs, derivatives with their dependencies, initial unknowns,
/// by 1-based index (states 1..=n, derivatives n+1..=2n, inputs, outputs).
fn fmi2_structure(w: &mut W, d: &Description<'_>) -> R {
    let v = d.vars;
    let (n, nu, ny) = (v.states.len(), v.inputs.len(), v.outputs.len());
    let known = |k: usize| if k < n { k + 1 } else { 2 * n + (k - n) + 1 };
    let unknown = |w: &mut W, index: usize, deps: Option<String>| -> R {
        structure_item(w, "Unknown", "index", index, deps)
    };
    w.create_element("ModelStructure")
        .write_inner_content(|w| {
            w.create_element("Outputs").write_inner_content(|w| {
                for k in 0..n {
                    unknown(w, k + 1, Some((k + 1).to_string()))?;
                }
                for k in 0..ny {
                    unknown(w, 2 * n + nu + k + 1, None)?;
                }
                Ok(())
            })?;
            w.create_element("Derivatives").write_inner_content(|w| {
                for (k, deps) in d.deps.iter().enumerate() {
                    unknown(w, n + k + 1, Some(list(deps.iter().map(|&j| known(j)))))?;
                }
                Ok(())
            })?;
            w.create_element("InitialUnknowns")
                .write_inner_content(|w| {
                    for k in 0..n {
                        unknown(w, n + k + 1, None)?;
                    }
                    for k in 0..ny {
                        unknown(w, 2 * n + nu + k + 1, None)?;
                    }
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(())
}

fn fmi2_body(w: &mut W, d: &Description<'_>) -> R {
    fmi2_interfaces(w, d)?;
    unit_definitions(w, d.vars)?;
    default_experiment(w)?;
    w.create_element("ModelVariables")
        .write_inner_content(|w| {
            for (vr, var) in model_variables(d, 1).iter().enumerate() {
                let attrs = var_attributes(var, vr);
                w.create_element("ScalarVariable")
                    .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
                    .write_inner_content(|w| {
                        w.create_element("Real")
                            .with_attributes(var.real.iter().map(|(k, v)| (*k, v.as_str())))
                            .write_empty()?;
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    fmi2_structure(w, d)
}

fn fmi3_body(w: &mut W, d: &Description<'_>) -> R {
    let v = d.vars;
    let (n, nu, ny, np) = (
        v.states.len(),
        v.inputs.len(),
        v.outputs.len(),
        v.params.len(),
    );
    let time_vr = 2 * n + nu + ny + np;
    if d.kind.me() {
        w.create_element("ModelExchange")
            .with_attribute(("modelIdentifier", d.identifier))
            .with_attribute(("providesDirectionalDerivatives", "true"))
            .with_attribute(("canGetAndSetFMUState", "true"))
            .with_attribute(("canSerializeFMUState", "true"))
            .write_empty()?;
    }
    if d.kind.cs() {
        w.create_element("CoSimulation")
            .with_attribute(("modelIdentifier", d.identifier))
            .with_attribute(("canHandleVariableCommunicationStepSize", "true"))
            .with_attribute(("providesDirectionalDerivatives", "true"))
            .with_attribute(("canGetAndSetFMUState", "true"))
            .with_attribute(("canSerializeFMUState", "true"))
            .write_empty()?;
    }
    unit_definitions(w, v)?;
    default_experiment(w)?;
    w.create_element("ModelVariables")
        .write_inner_content(|w| {
            w.create_element("Float64")
                .with_attribute(("name", "time"))
                .with_attribute(("valueReference", time_vr.to_string().as_str()))
                .with_attribute(("causality", "independent"))
                .with_attribute(("variability", "continuous"))
                .with_attribute(("description", "simulation time"))
                .write_empty()?;
            for (vr, var) in model_variables(d, 0).iter().enumerate() {
                let mut attrs = var_attributes(var, vr);
                attrs.extend(var.real.iter().cloned());
                w.create_element("Float64")
                    .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
                    .write_empty()?;
            }
            Ok(())
        })?;
    fmi3_structure(w, d)
}

/// FMI 3's `<ModelStructure>` by value reference (states 0..n, derivatives n..2n, inputs
/// 2n..2n+nu, outputs after them).
fn fmi3_structure(w: &mut W, d: &Description<'_>) -> R {
    let v = d.vars;
    let (n, nu, ny) = (v.states.len(), v.inputs.len(), v.outputs.len());
    let known = |k: usize| if k < n { k } else { 2 * n + (k - n) };
    let item = |w: &mut W, tag: &str, vr: usize, deps: Option<String>| -> R {
        structure_item(w, tag, "valueReference", vr, deps)
    };
    w.create_element("ModelStructure")
        .write_inner_content(|w| {
            for k in 0..n {
                item(w, "Output", k, Some(k.to_string()))?;
            }
            for k in 0..ny {
                item(w, "Output", 2 * n + nu + k, None)?;
            }
            for (k, deps) in d.deps.iter().enumerate() {
                let deps = list(deps.iter().map(|&j| known(j)));
                item(w, "ContinuousStateDerivative", n + k, Some(deps))?;
            }
            for k in 0..n {
                item(w, "InitialUnknown", n + k, None)?;
            }
            for k in 0..ny {
                item(w, "InitialUnknown", 2 * n + nu + k, None)?;
            }
            Ok(())
        })?;
    Ok(())
}

/// Writes FMI 3's `sources/buildDescription.xml`: one build configuration compiling `sources`
/// as C99.
pub fn build_description(identifier: &str, sources: &[String]) -> std::io::Result<String> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    w.create_element("fmiBuildDescription")
        .with_attribute(("fmiVersion", "3.0"))
        .write_inner_content(|w| {
            w.create_element("BuildConfiguration")
                .with_attribute(("modelIdentifier", identifier))
                .write_inner_content(|w| {
                    w.create_element("SourceFileSet")
                        .with_attribute(("language", "C99"))
                        .write_inner_content(|w| {
                            for s in sources {
                                w.create_element("SourceFile")
                                    .with_attribute(("name", s.as_str()))
                                    .write_empty()?;
                            }
                            Ok(())
                        })?;
                    Ok(())
                })?;
            Ok(())
        })?;
    Ok(String::from_utf8(w.into_inner()).expect("the XML writer writes UTF-8"))
}
