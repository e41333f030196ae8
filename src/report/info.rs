//! The report of `ctc models`: what each shipped model is.

use serde::Serialize;

use crate::registry::Registry;

/// One model in `ctc models --json` (a JSON array of these).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelReport {
    /// The model's name (snake case), as the commands take it.
    pub name: String,
    /// Its state names, in state-vector order.
    pub states: Vec<String>,
    /// Its input names (e.g. the steering angle), in order.
    pub inputs: Vec<String>,
    /// Its output names, in order.
    pub outputs: Vec<String>,
    /// Its parameter names, in parameter-vector order.
    pub params: Vec<String>,
    /// The name of its speed parameter, or null.
    pub speed_param: Option<String>,
    /// The first sentence of its documentation ([`doc_line`]).
    pub doc: String,
    /// Whether a default parameter file ships with it (`ctc params NAME`).
    pub has_default_params: bool,
}

/// The reports of every model in `registry`, in its order.
pub fn models(registry: &Registry) -> Vec<ModelReport> {
    let names = |s: &[&str]| s.iter().map(|s| (*s).to_owned()).collect();
    registry
        .entries()
        .iter()
        .map(|e| {
            let info = e.model.info();
            ModelReport {
                name: e.name.to_owned(),
                states: names(info.states),
                inputs: names(info.inputs),
                outputs: names(info.outputs),
                params: info.params.iter().map(|p| p.name.to_owned()).collect(),
                speed_param: info.speed.map(str::to_owned),
                doc: doc_line(info.doc),
                has_default_params: e.default_params.is_some(),
            }
        })
        .collect()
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
