//! The frame of the C files: the banner, the tables of names, the helpers (`powi`, `sign`),
//! the mass-matrix block solve, and the header.

use super::Gen;
use super::syntax::{comment, string};
use std::fmt::Write as _;

impl Gen<'_> {
    pub(super) fn banner(&self, source_name: &str, command: &str, what: &str) -> String {
        let name = self.sys.lowered.def.name.to_string();
        let mut s = format!(
            "/* {}.{} -- C99 {what} of the model `{name}`.\n *\n * Generated from {} by `{}`;\n * \
             do not edit by hand. The contract is described in docs/c-code.md of ctc-dynamics.\n",
            self.pfx,
            if what == "header" { "h" } else { "c" },
            comment(source_name),
            comment(command)
        );
        if what == "header" && !self.sys.lowered.def.doc.is_empty() {
            s.push_str(" *\n");
            for line in &self.sys.lowered.def.doc {
                let line = comment(line.trim_end());
                if line.trim().is_empty() {
                    s.push_str(" *\n");
                } else {
                    let _ = writeln!(s, " * {}", line.trim_start());
                }
            }
        }
        s.push_str(" */");
        s
    }

    pub(super) fn tables(&self) -> String {
        let l = &self.sys.lowered;
        let def = &l.def;
        let upfx = &self.upfx;
        let mut s = String::new();
        let table = |s: &mut String, what: &str, len: &str, names: Vec<String>| {
            let _ = write!(
                s,
                "const char *const {}_{what}_names[{upfx}_{len} + 1] = {{",
                self.pfx
            );
            for n in names {
                let _ = write!(s, "{}, ", string(&n));
            }
            s.push_str("0};\n");
        };
        table(
            &mut s,
            "state",
            "N",
            def.states.iter().map(|d| d.name.to_string()).collect(),
        );
        table(
            &mut s,
            "input",
            "NU",
            def.inputs.iter().map(|d| d.name.to_string()).collect(),
        );
        table(
            &mut s,
            "output",
            "NY",
            def.unknowns.iter().map(|d| d.name.to_string()).collect(),
        );
        table(
            &mut s,
            "named_output",
            "NO",
            l.outputs.iter().map(|o| o.name.clone()).collect(),
        );
        table(
            &mut s,
            "param",
            "NP",
            def.params.iter().map(|d| d.name.to_string()).collect(),
        );
        let speed = match l.speed {
            Some(i) => string(&def.params[i].name.to_string()),
            None => "0".into(),
        };
        let _ = writeln!(s, "const char *const {}_speed_param = {speed};", self.pfx);
        s
    }

    pub(super) fn helpers(&self) -> String {
        let mut s = String::new();
        if self.powi {
            s.push_str(POWI);
        }
        if self.sign {
            if !s.is_empty() {
                s.push('\n');
            }
            s.push_str(SIGN);
        }
        s.replace("@P@", &self.pfx)
    }

    /// The block solve of `ctc_runtime::solve_mass`: unit rows read off, the rest by LU with
    /// partial pivoting, the operations of nalgebra's `LU::new` and `LU::solve` in their order.
    pub(super) fn solve(&self) -> String {
        let mb = &self.blocks;
        let (nt, nd) = (mb.unit.len(), mb.other_rows.len());
        let maxm = self.n().max(self.nu()).max(1);
        let list = |v: &mut dyn Iterator<Item = usize>| {
            v.map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
        };
        let mut body = String::new();
        if nt > 0 {
            body.push_str(SOLVE_UNIT_DECL);
        }
        if nd > 0 {
            body.push_str(SOLVE_BLOCK);
            let acc = if nt > 0 { SOLVE_ACC } else { "" };
            body = body.replace("@ACC@", acc);
        } else {
            body.push_str("    (void)a;\n");
        }
        if nt > 0 {
            body.push_str(SOLVE_UNIT_COPY);
        }
        if nd > 0 {
            body.push_str(SOLVE_BLOCK_COPY);
        }
        SOLVE
            .replace("@BODY@", &body)
            .replace("@UR@", &list(&mut mb.unit.iter().map(|u| u.0)))
            .replace("@UC@", &list(&mut mb.unit.iter().map(|u| u.1)))
            .replace("@OR@", &list(&mut mb.other_rows.iter().copied()))
            .replace("@OC@", &list(&mut mb.other_cols.iter().copied()))
            .replace("@NT@", &nt.to_string())
            .replace("@ND@", &nd.to_string())
            .replace("@M@", &maxm.to_string())
            .replace("@UP@", &self.upfx)
            .replace("@P@", &self.pfx)
    }

    /// The header's `typedef struct { double field; ... } PFX_params;`: one field per
    /// parameter in declaration order, its doc (and DSL name, if renamed) as a comment.
    fn params_struct(&self, h: &mut String, name: &str) {
        let def = &self.sys.lowered.def;
        let pty = format!("{}_params", self.pfx);
        let _ = writeln!(
            h,
            "\n/* The parameters of `{name}`, in declaration order (a name C cannot take as a \
             field has `_` appended). */\ntypedef struct {{"
        );
        for (f, d) in self.fields.iter().zip(&def.params) {
            let doc = d
                .doc
                .split('\n')
                .map(str::trim)
                .collect::<Vec<_>>()
                .join(" ");
            let renamed = if d.name != f.as_str() {
                format!(" (DSL name `{}`)", d.name)
            } else {
                String::new()
            };
            let text = comment(format!("{doc}{renamed}").trim());
            if text.is_empty() {
                let _ = writeln!(h, "    double {f};");
            } else {
                let _ = writeln!(h, "    double {f}; /* {text} */");
            }
        }
        let _ = writeln!(h, "}} {pty};\n");
    }

    pub(super) fn header(
        &self,
        source_name: &str,
        command: &str,
        defaults: bool,
        name: &str,
    ) -> String {
        let l = &self.sys.lowered;
        let (pfx, upfx) = (&self.pfx, &self.upfx);
        let pty = format!("{pfx}_params");
        let mut h = String::new();
        let _ = writeln!(h, "{}", self.banner(source_name, command, "header"));
        let _ = writeln!(h, "#ifndef {upfx}_H\n#define {upfx}_H\n");
        let _ = writeln!(h, "#ifdef __cplusplus\nextern \"C\" {{\n#endif\n");
        let _ = writeln!(
            h,
            "/* Number of states. */\n#define {upfx}_N {}",
            l.states.len()
        );
        let _ = writeln!(
            h,
            "/* Number of inputs. */\n#define {upfx}_NU {}",
            l.inputs.len()
        );
        let _ = writeln!(
            h,
            "/* Number of outputs (eliminated unknowns). */\n#define {upfx}_NY {}",
            l.unknowns.len()
        );
        let _ = writeln!(
            h,
            "/* Number of named outputs (`output NAME = ...;`), after the NY unknowns in the \
             output Jacobians. */\n#define {upfx}_NO {}",
            l.outputs.len()
        );
        let _ = writeln!(
            h,
            "/* Number of parameters. */\n#define {upfx}_NP {}",
            l.params.len()
        );
        let _ = writeln!(
            h,
            "/* Number of `require` conditions ({pfx}_validate). */\n#define {upfx}_NREQ {}",
            l.requires.len()
        );
        if defaults {
            let _ = writeln!(
                h,
                "/* {pfx}_default_params() exists. */\n#define {upfx}_HAS_DEFAULTS 1"
            );
        }
        self.params_struct(&mut h, name);
        let _ = writeln!(
            h,
            "/* Names, NULL-terminated: states (x order), inputs (u order), outputs (y order),\n   \
             parameters (DSL names, declaration order); the speed parameter, or NULL. */"
        );
        for (what, len) in [
            ("state", "N"),
            ("input", "NU"),
            ("output", "NY"),
            ("named_output", "NO"),
            ("param", "NP"),
        ] {
            let _ = writeln!(
                h,
                "extern const char *const {pfx}_{what}_names[{upfx}_{len} + 1];"
            );
        }
        let _ = writeln!(h, "extern const char *const {pfx}_speed_param;\n");
        let sig = format!("const double *x, const double *u, const {pty} *p");
        let decls = [
            (
                "xdot = f(x, u; p) (N); all NaN if the mass matrix is singular.",
                format!("void {pfx}_rhs({sig}, double *xdot);"),
            ),
            (
                "df/dx, row-major N x N; mean of the one-sided derivatives at switching points.",
                format!("void {pfx}_jacobian({sig}, double *J);"),
            ),
            (
                "df/du, row-major N x NU.",
                format!("void {pfx}_input_jacobian({sig}, double *J);"),
            ),
            (
                "The eliminated unknowns (NY), in declaration order.",
                format!("void {pfx}_outputs({sig}, double *y);"),
            ),
            (
                "The mass matrix A of A xdot + B x = V(x, u), row-major N x N.",
                format!("void {pfx}_mass_matrix({sig}, double *A);"),
            ),
            (
                "The linear matrix B(p), row-major N x N.",
                format!("void {pfx}_linear_matrix(const {pty} *p, double *B);"),
            ),
            (
                "0 if every `require` holds, else the 1-based index of the first that fails.",
                format!("int {pfx}_validate(const {pty} *p);"),
            ),
            (
                "The text of `require` k (1-based), or NULL.",
                format!("const char *{pfx}_require_message(int k);"),
            ),
            (
                "Parameters from / to an array in declaration order (NP values).",
                format!(
                    "void {pfx}_params_from_array(const double *values, {pty} *p);\nvoid \
                     {pfx}_params_to_array(const {pty} *p, double *values);"
                ),
            ),
        ];
        for (doc, d) in decls.into_iter().chain(self.output_decls(&sig)) {
            let _ = writeln!(h, "/* {doc} */\n{d}");
        }
        if defaults {
            let _ = writeln!(
                h,
                "/* The default parameter set (the model's parameter file). */\n{pty} \
                 {pfx}_default_params(void);"
            );
        }
        let _ = writeln!(
            h,
            "\n#ifdef __cplusplus\n}}\n#endif\n\n#endif /* {upfx}_H */"
        );
        h
    }
}

/// `@P@_powi`: the multiplication sequence of Rust's `f64::powi` (LLVM's expansion and
/// compiler-builtins' `__powidf2` agree), so powers agree bitwise.
const POWI: &str =
    "/* b^k for an integer k >= 0 by repeated squaring: the multiplications of Rust's
   f64::powi, in its order. */
static double @P@_powi(double b, long k)
{
    double r = 1.0;
    for (;;) {
        if (k % 2 != 0) {
            r *= b;
        }
        k /= 2;
        if (k == 0) {
            break;
        }
        b *= b;
    }
    return r;
}
";

/// `@P@_sign`, as `ctc_runtime::sign`.
const SIGN: &str = "/* sign(v): -1, 0 or 1 (a zero keeps the sign of v; NaN stays NaN). */
static double @P@_sign(double v)
{
    return v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : v * 0.0;
}
";

/// The solve, around the pieces below.
const SOLVE: &str =
    "/* Solves A X = R for X (R and X are N x m, row-major) by the rule of ctc_runtime::solve_mass:
 * the unit rows of A (kinematic equations) are read off; the other rows and columns, the block
 * A_DE, are solved by Gaussian elimination with partial pivoting. All NaN if A is singular. */
static void @P@_solve_mass(const double *a, const double *r, int m, double *x)
{
@BODY@}
";

const SOLVE_UNIT_DECL: &str =
    "    /* Unit rows: row unit_row[t] of A is the unit vector of column unit_col[t]. */
    static const int unit_row[@NT@] = {@UR@};
    static const int unit_col[@NT@] = {@UC@};
";

const SOLVE_BLOCK: &str = "    static const int other_row[@ND@] = {@OR@};
    static const int other_col[@ND@] = {@OC@};
    double lu[@ND@ * @ND@];
    double rd[@ND@ * @M@];
    /* A_DE, and R_D minus A_Dc R_t for each unit row (t, c). */
    for (int i = 0; i < @ND@; ++i) {
        for (int j = 0; j < @ND@; ++j) {
            lu[i * @ND@ + j] = a[other_row[i] * @UP@_N + other_col[j]];
        }
        for (int k = 0; k < m; ++k) {
            double acc = r[other_row[i] * m + k];
@ACC@            rd[i * m + k] = acc;
        }
    }
    /* LU factorisation with partial pivoting (the first largest |entry|), rows of rd along. */
    for (int j = 0; j < @ND@; ++j) {
        int piv = j;
        double best = fabs(lu[j * @ND@ + j]);
        for (int i = j + 1; i < @ND@; ++i) {
            if (fabs(lu[i * @ND@ + j]) > best) {
                best = fabs(lu[i * @ND@ + j]);
                piv = i;
            }
        }
        if (lu[piv * @ND@ + j] == 0.0) {
            for (int k = 0; k < @UP@_N * m; ++k) {
                x[k] = NAN;
            }
            return;
        }
        if (piv != j) {
            for (int k = 0; k < @ND@; ++k) {
                const double s = lu[j * @ND@ + k];
                lu[j * @ND@ + k] = lu[piv * @ND@ + k];
                lu[piv * @ND@ + k] = s;
            }
            for (int k = 0; k < m; ++k) {
                const double s = rd[j * m + k];
                rd[j * m + k] = rd[piv * m + k];
                rd[piv * m + k] = s;
            }
        }
        {
            const double inv = 1.0 / lu[j * @ND@ + j];
            for (int i = j + 1; i < @ND@; ++i) {
                const double f = lu[i * @ND@ + j] * inv;
                lu[i * @ND@ + j] = f;
                for (int k = j + 1; k < @ND@; ++k) {
                    lu[i * @ND@ + k] = lu[i * @ND@ + k] - lu[j * @ND@ + k] * f;
                }
            }
        }
    }
    /* Forward substitution (unit lower triangle), then back substitution, column by column. */
    for (int k = 0; k < m; ++k) {
        for (int j = 0; j < @ND@ - 1; ++j) {
            const double c = rd[j * m + k];
            for (int i = j + 1; i < @ND@; ++i) {
                rd[i * m + k] = rd[i * m + k] - c * lu[i * @ND@ + j];
            }
        }
        for (int j = @ND@ - 1; j >= 0; --j) {
            const double c = rd[j * m + k] / lu[j * @ND@ + j];
            rd[j * m + k] = c;
            for (int i = 0; i < j; ++i) {
                rd[i * m + k] = rd[i * m + k] - c * lu[i * @ND@ + j];
            }
        }
    }
";

const SOLVE_ACC: &str = "            for (int t = 0; t < @NT@; ++t) {
                acc = acc - a[other_row[i] * @UP@_N + unit_col[t]] * r[unit_row[t] * m + k];
            }
";

const SOLVE_UNIT_COPY: &str = "    for (int t = 0; t < @NT@; ++t) {
        for (int k = 0; k < m; ++k) {
            x[unit_col[t] * m + k] = r[unit_row[t] * m + k];
        }
    }
";

const SOLVE_BLOCK_COPY: &str = "    for (int j = 0; j < @ND@; ++j) {
        for (int k = 0; k < m; ++k) {
            x[other_col[j] * m + k] = rd[j * m + k];
        }
    }
";
