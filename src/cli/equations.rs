//! `ctc equations MODEL|FILE.ctc [--latex]`: the model's derived equations of motion, one per
//! state (`Σ_j A_ij der(x_j) == −R_i`), in DSL syntax or as LaTeX ([`codegen::equations`]).
//! For a model written from energies this is what Lagrange's equations gave.

use clap::Args;

use super::{CliError, print};

/// `ctc equations`.
#[derive(Debug, Args)]
pub struct EquationsArgs {
    /// The model: a name (see `ctc models`) or a `.ctc` model file.
    #[arg(value_name = "MODEL|FILE.ctc")]
    pub model: String,
    /// Print LaTeX (an `align*` environment) instead of DSL syntax.
    #[arg(long)]
    pub latex: bool,
}

/// Derives the model and prints its equations.
pub fn equations(args: &EquationsArgs) -> Result<(), CliError> {
    let file = super::generate::model_source(&args.model, "print")?;
    let syntax = if args.latex {
        codegen::equations::Syntax::Latex
    } else {
        codegen::equations::Syntax::Dsl
    };
    print(&codegen::equations::equations(file.system(), syntax))
}
