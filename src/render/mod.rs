//! Rendering of the reports ([`crate::report`]): text for the terminal, JSON, CSV tables and
//! SVG figures, and the atomic output directories they are written to.
//!
//! - [`text`]: aligned tables and number formats; [`linear`] and [`dynamics`] hold each
//!   command's summary text and the files of its `--out` directory.
//! - [`bifurcations`]: `ctc hopf-curve`'s summary and files.
//! - [`output`]: atomic output directories ([`output::OutDir`]) and the CSV and JSON writers.
//! - [`plot`]: the one plotting layer (one palette, one axis-range helper, one error type).

pub mod bifurcations;
pub mod dynamics;
pub mod linear;
pub mod output;
pub mod plot;
pub mod text;

/// Why the files of a result could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// A file of the output directory could not be written.
    #[error(transparent)]
    Output(#[from] output::OutputError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
}

/// The label of parameter `name`'s axis: `name [unit]` with the unit from the parameter's doc
/// comment (a trailing `[unit]`), else the name.
pub fn axis_label(model: &dyn ctc_runtime::Model, name: &str) -> String {
    match unit(model, name) {
        Some(u) => format!("{name} [{u}]"),
        None => name.to_owned(),
    }
}

/// The unit of parameter `name`: the `[...]` that ends its doc comment.
pub fn unit(model: &dyn ctc_runtime::Model, name: &str) -> Option<&'static str> {
    let info = model.info();
    let doc = info.params.get(info.param_index(name)?)?.doc.trim_end();
    let open = doc.rfind('[')?;
    doc.ends_with(']').then(|| &doc[open + 1..doc.len() - 1])
}
