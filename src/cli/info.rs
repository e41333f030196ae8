//! `ctc models` and `ctc params`: what is available, and the default parameter files.

use ctc::registry::{Registry, RegistryError};
use ctc::render::text::Table;
use ctc::report::{self, doc_line};

use super::args::{ModelsArgs, ParamsArgs};
use super::{CliError, print, print_json};

/// `ctc models`: a table of name, number of states, speed parameter and one-line description.
pub fn models(args: &ModelsArgs) -> Result<(), CliError> {
    let registry = Registry::shipped();
    if args.json {
        return print_json(&report::models(&registry));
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

/// `ctc params MODEL`: the model's shipped parameter file, verbatim.
pub fn params(args: &ParamsArgs) -> Result<(), CliError> {
    let registry = Registry::shipped();
    let entry = registry.get(&args.model)?;
    let text = entry
        .default_params
        .ok_or_else(|| RegistryError::NoDefaults {
            model: entry.name.to_owned(),
        })?;
    print(text)
}
