//! `ctc models` and `ctc params`: what is available, and the default parameter files.

use ctc::registry::{Registry, RegistryError, Resolved};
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
