//! `ctc models` and `ctc params`: what is available, and the default parameter files.

use ctc::registry::{Registry, RegistryError, Resolved};
use serde::Serialize;

use super::args::{ModelsArgs, ParamsArgs};
use super::text::Table;
use super::{CliError, print, print_json};

/// One model in `ctc models --json`.
#[derive(Serialize)]
struct ModelJson<'a> {
    name: &'a str,
    states: &'a [&'a str],
    inputs: &'a [&'a str],
    outputs: &'a [&'a str],
    params: Vec<&'a str>,
    speed_param: Option<&'a str>,
    doc: String,
    has_default_params: bool,
}

/// `ctc models`: a table of name, number of states, speed parameter and one-line description.
pub fn models(args: &ModelsArgs) -> Result<(), CliError> {
    let registry = Registry::shipped();
    if args.json {
        let list: Vec<ModelJson> = registry
            .entries()
            .iter()
            .map(|e| {
                let info = e.model.info();
                ModelJson {
                    name: e.name,
                    states: info.states,
                    inputs: info.inputs,
                    outputs: info.outputs,
                    params: info.params.iter().map(|p| p.name).collect(),
                    speed_param: info.speed,
                    doc: doc_line(info.doc),
                    has_default_params: e.default_params.is_some(),
                }
            })
            .collect();
        return print_json(&list);
    }
    let mut t = Table::new(&["model", "states", "speed", "description"]);
    for e in registry.entries() {
        let info = e.model.info();
        t.row(vec![
            e.name.to_owned(),
            info.n().to_string(),
            info.speed.unwrap_or("-").to_owned(),
            doc_line(info.doc),
        ]);
    }
    print(&t.render())
}

/// `ctc params MODEL`: the model's shipped parameter file, verbatim; `ctc params FILE.ctc`: a
/// starting parameter file for the model file (every parameter with its doc and `require`s,
/// each value a placeholder to fill in).
pub fn params(args: &ParamsArgs) -> Result<(), CliError> {
    let registry = Registry::shipped();
    if let Resolved::File(f) = registry.resolve(&args.model)? {
        return print(&f.params_template());
    }
    let entry = registry.get(&args.model)?;
    let text = entry
        .default_params
        .ok_or_else(|| RegistryError::NoDefaults {
            model: entry.name.to_owned(),
        })?;
    print(text)
}

/// The first sentence of a doc comment on one line, at most 100 characters.
pub fn doc_line(doc: &str) -> String {
    let flat = doc.split_whitespace().collect::<Vec<_>>().join(" ");
    // A sentence ends at ". " before a capital letter (not at "et al. 2017").
    let end = flat
        .match_indices(". ")
        .map(|(i, _)| i)
        .find(|&i| flat[i + 2..].chars().next().is_some_and(char::is_uppercase));
    let sentence = match end {
        Some(i) => &flat[..=i],
        None => flat.as_str(),
    };
    if sentence.chars().count() > 100 {
        let cut: String = sentence.chars().take(99).collect();
        format!("{}…", cut.trim_end())
    } else {
        sentence.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doc_line_is_the_first_sentence_on_one_line() {
        assert_eq!(
            doc_line(" Pacejka's model.\n More text. "),
            "Pacejka's model."
        );
        assert_eq!(doc_line(" No full stop\n here"), "No full stop here");
        assert_eq!(
            doc_line("Zhang et al. 2017, a model. Second."),
            "Zhang et al. 2017, a model."
        );
        let long = "x ".repeat(80);
        assert_eq!(doc_line(&long).chars().count(), 100);
    }
}
