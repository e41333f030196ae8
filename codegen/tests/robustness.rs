//! Regression tests for the engine's robustness (issue 9, items 4–8): models that are singular
//! or meaningless are rejected with a diagnostic, constant folding never panics and never
//! emits a constant that is not finite, long input never overflows the stack (run on a thread
//! with rustc's 8 MiB main-thread stack) nor rustc's on the emitted code, nesting beyond the
//! parser's limit is one diagnostic, and include cycles, long sums, chains of functions and
//! "did you mean" cost work linear in their size (checked by work counts, never by time).

use codegen::cse::MAX_CHAIN;
use codegen::derive::System;
use codegen::expr::{ExprId, Graph, Node};
use codegen::parse::MAX_NESTING;
use codegen::text::parse_in;
use codegen::{Diagnostics, EmitOptions, Expansion};
use proc_macro2::TokenStream;
use std::str::FromStr;

/// Runs `f` on a thread with an 8 MiB stack, like the compiler's main thread where the
/// `model!` macro runs.
fn on_rustc_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(f)
        .expect("spawn")
        .join()
        .expect("the test thread did not panic")
}

fn tokens(src: &str) -> TokenStream {
    TokenStream::from_str(src).expect("test model tokenizes")
}

fn derive(src: &str) -> Result<System, Diagnostics> {
    let mut no_includes = |p: &str| Err(format!("no includes in tests (asked for {p})"));
    codegen::derive_source(tokens(src), &mut no_includes)
}

/// The error messages of a model that must not derive.
#[track_caller]
fn errors(src: &str) -> Vec<String> {
    match derive(src) {
        Ok(_) => panic!("model was accepted:\n{src}"),
        Err(d) => d.list().iter().map(|d| d.message.clone()).collect(),
    }
}

/// Asserts that the model is rejected with exactly one error containing `needle`.
#[track_caller]
fn rejected_with(src: &str, needle: &str) {
    let errs = errors(src);
    assert_eq!(
        errs.len(),
        1,
        "expected one error for\n{src}\ngot {errs:#?}"
    );
    assert!(
        errs[0].contains(needle),
        "error for\n{src}\nis `{}`, expected it to contain `{needle}`",
        errs[0]
    );
}

/// Expands a model to Rust, parses it with `syn` and prints it with `prettyplease` (as the
/// generator does before `rustfmt`): the text of the emitted code.
#[track_caller]
fn expand_and_format(src: TokenStream) -> String {
    let mut no_includes = |p: &str| Err(format!("no includes in tests (asked for {p})"));
    match codegen::expand(src, &mut no_includes, &EmitOptions::default()) {
        Expansion::Ok(ts) => {
            let file: syn::File = syn::parse2(ts).expect("emitted code parses");
            prettyplease::unparse(&file)
        }
        Expansion::Err(d, _) => panic!("model was rejected:\n{d}"),
    }
}

fn oscillator(eq_v: &str) -> String {
    format!("model T {{ params {{ a, b }} states {{ x, v }} der(x) == v; {eq_v}; }}")
}

// ---- item 5: singular or meaningless models ----

#[test]
fn numerically_singular_mass_matrix_is_rejected() {
    // Guards: A = [[1, 1], [1, 1]] is structurally regular but singular for every parameter set.
    rejected_with(
        "model T { states { x, v } der(x) + der(v) == v; der(x) + der(v) == -x; }",
        "coefficient matrix is singular",
    );
    // Likewise with parameters: the second row is `a` times the first.
    rejected_with(
        "model T { params { a, b } states { x, v } b * der(x) + der(v) == v; \
         a * b * der(x) + a * der(v) == -x; }",
        "coefficient matrix is singular",
    );
}

#[test]
fn redundant_unknown_giving_a_zero_mass_matrix_is_rejected() {
    // Guards: eliminating `F` leaves A = [[0]]: the unknown and the derivative are not both
    // determined.
    rejected_with(
        "model T { states { x } unknowns { F } der(x) + F == 0; F + der(x) == x; }",
        "coefficient matrix is singular",
    );
}

#[test]
fn regular_models_with_parameter_dependent_mass_are_accepted() {
    // Guards: the singularity test does not reject a regular (if ill-scaled) coefficient matrix.
    derive(
        "model T { params { a, m } states { x, v } unknowns { F } der(x) == v; \
         m * der(v) + 1e-9 * der(x) == F; F == -a * x; }",
    )
    .unwrap_or_else(|d| panic!("{d}"));
    derive(&oscillator("1e-12 * der(v) + der(x) == -a * x")).unwrap_or_else(|d| panic!("{d}"));
}

#[test]
fn division_by_zero_is_rejected() {
    // Guards: `x / 0` and `der(x) / 0` were accepted (and emitted as a division by zero).
    rejected_with(&oscillator("der(v) == x / 0"), "division by zero");
    rejected_with(
        "model T { states { x } der(x) / 0 == -x; }",
        "division by zero",
    );
    rejected_with(&oscillator("der(v) == x / (a - a)"), "division by zero");
}

#[test]
fn unused_const_dividing_by_zero_is_rejected() {
    // Guards: a `const` no equation uses was never evaluated, so `1 / 0` went unnoticed.
    rejected_with(
        "model T { const z = 1 / 0; states { x } der(x) == -x; }",
        "division by zero",
    );
}

#[test]
fn duplicate_fn_argument_is_rejected() {
    // Guards: `fn f(a, a)` was accepted, the second `a` silently shadowing the first.
    rejected_with(
        "model T { fn f(a, a) { a } states { x } der(x) == f(x, 1); }",
        "two arguments of `f`",
    );
}

#[test]
fn parameter_named_require_is_accepted() {
    // Guards: a parameter `require` was taken for a `require` statement.
    let sys = derive(
        "model T { params { require } states { x } fn g(require) { require * 2 } \
         require * der(x) == -g(x); require require > 0, \"positive\"; }",
    )
    .unwrap_or_else(|d| panic!("{d}"));
    assert_eq!(sys.lowered.requires.len(), 1);
}

// ---- item 6: folding that overflows ----

/// Every number in the graph is finite.
fn all_numbers_finite(g: &Graph) -> bool {
    (0..g.len()).all(|i| match g.node(ExprId::from_index(i)) {
        Node::Num(b) => f64::from_bits(*b).is_finite(),
        _ => true,
    })
}

#[test]
fn overflowing_constant_folding_does_not_panic() {
    // Guards: "non-finite constant in expression graph" panics of the constructors.
    for src in [
        "x^1e308 * x^1e308",
        "(x^1e200)^1e200",
        "1e308 * sqrt(4*x) * sqrt(4*x)",
        "(1e200 * x)^2",
        "1e308 * x * 1e308",
        "1e308 * x + 1e308 * x",
        "x^2^2^2^2^2",
        "ln(0) * x",
    ] {
        let mut g = Graph::new();
        let e = parse_in(&mut g, src);
        assert!(g.take_overflow(), "`{src}`: the skipped fold is reported");
        assert!(all_numbers_finite(&g), "`{src}`: a number is not finite");
        // The unfolded expression still has the value the arithmetic gives.
        let v = g.eval(e, &|_| 2.0);
        assert!(!v.is_finite() || v.abs() > 1e300, "`{src}` = {v}");
    }
}

#[test]
fn overflowing_constant_folding_is_a_diagnostic() {
    // Guards: the three panicking inputs of issue 9 item 6 are now one error each.
    for rhs in [
        "x^1e308 * x^1e308",
        "(x^1e200)^1e200",
        "1e308 * sqrt(4*x) * sqrt(4*x)",
    ] {
        let src = oscillator(&format!("der(v) == {rhs}"));
        rejected_with(&src, "overflow");
    }
}

// ---- item 4: constant subexpressions that are not finite ----

#[test]
fn non_finite_constant_subexpression_is_a_diagnostic() {
    // Guards: `ln(0)`, `sqrt(-1)`, `2^2^2^2^2` were emitted as `0.0.ln()` (does not compile),
    // and `(1e200 * a)^2` as `1e200.powi(2) * a.powi(2)`.
    for (rhs, needle) in [
        ("-x + ln(0)", "not a finite number"),
        ("-x * sqrt(-1)", "not a finite number"),
        ("x^2^2^2^2^2", "not a finite number"),
        ("(1e200 * a)^2 * x", "overflow"),
        ("-x + 0^-1", "not a finite number"),
    ] {
        rejected_with(&oscillator(&format!("der(v) == {rhs}")), needle);
    }
}

// ---- item 7: deep and long input ----

fn repeat(s: &str, n: usize) -> String {
    s.repeat(n)
}

#[test]
fn deeply_nested_and_long_input_does_not_overflow_the_stack() {
    // Guards: stack overflows (the compiler aborting) in the parser, lowering, differentiation
    // and emission, and in `syn`/`prettyplease` over the emitted code, for the sizes of issue 9:
    // long sums, products and `let` chains are handled; nesting (parentheses, calls, unary
    // minus, powers) is handled up to the parser's limit and one diagnostic beyond it (see
    // `nesting_beyond_the_limit_is_one_diagnostic`).
    let n = MAX_NESTING as usize;
    let cases: Vec<(&str, String)> = vec![
        (
            "parentheses at the nesting limit",
            format!("{}x{}", repeat("(", n), repeat(")", n)),
        ),
        (
            "sin( at the nesting limit",
            format!("{}a{}", repeat("sin(", n), repeat(")", n)) + " * x",
        ),
        (
            "a sum of 9,000 terms",
            (0..9000)
                .map(|i| format!("{}.5 * x", i + 1))
                .collect::<Vec<_>>()
                .join(" + "),
        ),
        (
            "a product of 3,600 factors",
            format!("(x + 1){}", repeat(" * 1.0001", 3600)),
        ),
        (
            "unary minus at the nesting limit",
            format!("{}x", repeat("-", n)),
        ),
        (
            "x^x^… at the nesting limit",
            format!("{}x", repeat("x^", n)),
        ),
    ];
    for (what, rhs) in cases {
        let src = oscillator(&format!("der(v) == {rhs}"));
        let code = on_rustc_stack(move || expand_and_format(tokens(&src)));
        assert!(code.contains("pub fn rhs"), "{what}: no rhs emitted");
    }
    // A chain of 7,300 `let`s, each using the one before.
    let mut lets = String::from("let l0 = x;");
    for i in 1..7300 {
        lets.push_str(&format!(" let l{i} = a * l{} + x;", i - 1));
    }
    let src = format!(
        "model T {{ params {{ a }} states {{ x, v }} {lets} der(x) == v; der(v) == l7299; }}"
    );
    let code = on_rustc_stack(move || expand_and_format(tokens(&src)));
    assert!(code.contains("pub fn jacobian"));
}

/// The line and column (1-based, as an editor shows them) where a diagnostic begins.
fn at(d: &codegen::Diagnostic) -> (usize, usize) {
    let lc = d.span.start();
    (lc.line, lc.column + 1)
}

#[test]
fn nesting_beyond_the_limit_is_one_diagnostic() {
    // Guards: `sin(` 4,500 deep (and `ln(`, `cos(`, `atan(` chains, nested `if`s) took
    // minutes (differentiation of a deep chain is quadratic), and deep parentheses, unary minus
    // and power towers made rustc overflow on the emitted code: one spanned error on the
    // operand where the nesting passes MAX_NESTING, and nothing deeper is parsed or derived.
    let n = MAX_NESTING as usize + 1;
    let ifs = |k: usize| {
        let mut e = String::from("x");
        for _ in 0..k {
            e = format!("if x > 0 {{ 2 * {e} }} else {{ x }}");
        }
        e
    };
    let else_ifs = |k: usize| {
        format!(
            "{} {{ x }}",
            (0..k)
                .map(|i| format!("if x > {i} {{ {i} }} else"))
                .collect::<Vec<_>>()
                .join(" ")
        )
    };
    let cases: Vec<(&str, String, String)> = vec![
        (
            "parentheses",
            format!("{}x{}", repeat("(", n), repeat(")", n)),
            repeat("(", n),
        ),
        (
            "calls",
            format!("{}a{}", repeat("sin(", n), repeat(")", n)) + " * x",
            repeat("sin(", n),
        ),
        (
            "unary minus",
            format!("{}x", repeat("- ", n)),
            repeat("- ", n),
        ),
        ("powers", format!("{}x", repeat("x^", n)), repeat("x^", n)),
        ("`if`s", ifs(n), String::new()),
        ("`else if`s", else_ifs(n), String::new()),
    ];
    for (what, rhs, before) in cases {
        let head = "model T { params { a, b } states { x, v } der(x) == v; der(v) == ";
        let src = format!("{head}{rhs}; }}");
        // (Spans are not `Send`: the thread returns the text and position.)
        let (count, all, message, pos) = on_rustc_stack(move || match derive(&src) {
            Ok(_) => panic!("{what}: nesting beyond the limit was accepted"),
            Err(d) => (
                d.count(),
                d.to_string(),
                d.list()[0].message.clone(),
                at(&d.list()[0]),
            ),
        });
        assert_eq!(count, 1, "{what}: {all}");
        assert!(
            message.contains(&format!("nested deeper than {MAX_NESTING} levels"))
                && message.contains("split it with `let`"),
            "{what}: {message}"
        );
        // On the operand that is one level too deep, after `before` (the source is one line).
        if !before.is_empty() {
            let col = head.len() + before.len() + 1;
            assert_eq!(pos, (1, col), "{what}: {message}");
        }
    }
    // One level less is accepted (the `if` and `else if` forms; the others above).
    for rhs in [ifs(n - 1), else_ifs(n - 1)] {
        let src = oscillator(&format!("der(v) == {rhs}"));
        let code = on_rustc_stack(move || expand_and_format(tokens(&src)));
        assert!(code.contains("pub fn rhs"));
    }
}

/// The depth of the deepest expression in an emitted file, as rustc's recursive passes see it
/// (one level per operator, call, method call, parenthesis, block and `if`).
fn max_expr_depth(file: &syn::File) -> usize {
    fn block(b: &syn::Block) -> usize {
        b.stmts
            .iter()
            .map(|s| match s {
                syn::Stmt::Local(l) => l.init.as_ref().map_or(0, |i| expr(&i.expr)),
                syn::Stmt::Expr(e, _) => expr(e),
                _ => 0,
            })
            .max()
            .unwrap_or(0)
    }
    fn exprs<'a>(es: impl IntoIterator<Item = &'a syn::Expr>) -> usize {
        es.into_iter().map(expr).max().unwrap_or(0)
    }
    fn expr(e: &syn::Expr) -> usize {
        use syn::Expr as E;
        1 + match e {
            E::Binary(b) => expr(&b.left).max(expr(&b.right)),
            E::Unary(u) => expr(&u.expr),
            E::Paren(p) => expr(&p.expr),
            E::MethodCall(m) => expr(&m.receiver).max(exprs(&m.args)),
            E::Call(c) => expr(&c.func).max(exprs(&c.args)),
            E::If(i) => expr(&i.cond)
                .max(block(&i.then_branch))
                .max(i.else_branch.as_ref().map_or(0, |(_, e)| expr(e))),
            E::Block(b) => block(&b.block),
            E::Array(a) => exprs(&a.elems),
            E::Tuple(t) => exprs(&t.elems),
            _ => 0,
        }
    }
    let fns = |items: &[syn::ImplItem]| {
        items
            .iter()
            .map(|i| match i {
                syn::ImplItem::Fn(f) => block(&f.block),
                _ => 0,
            })
            .max()
            .unwrap_or(0)
    };
    file.items
        .iter()
        .map(|i| match i {
            syn::Item::Impl(im) => fns(&im.items),
            syn::Item::Fn(f) => block(&f.block),
            _ => 0,
        })
        .max()
        .unwrap_or(0)
}

/// The emitted file of a model, parsed.
fn emitted(src: &str) -> syn::File {
    let mut no_includes = |p: &str| Err(format!("no includes in tests (asked for {p})"));
    match codegen::expand(tokens(src), &mut no_includes, &EmitOptions::default()) {
        Expansion::Ok(ts) => syn::parse2(ts).expect("emitted code parses"),
        Expansion::Err(d, _) => panic!("model was rejected:\n{d}"),
    }
}

#[test]
fn long_sum_is_emitted_shallow_enough_for_rustc() {
    // Guards: a polynomial of 8,000 distinct terms was emitted as one `a + b + …` chain, which
    // rustc parses as a left-deep tree 8,000 levels deep and crashed on (SIGSEGV, its stack);
    // long products and quotients alike. Chains are cut into `let`-bound partial results.
    let poly = (0..8000)
        .map(|i| format!("{}.5 * x^{}", i + 1, i + 2))
        .collect::<Vec<_>>()
        .join(" + ");
    let params = (0..300).map(|i| format!("p{i}")).collect::<Vec<_>>();
    let product = params.join(" * ");
    let src = format!(
        "model T {{ params {{ {} }} states {{ x, v }} der(x) == v; \
         der(v) == {poly} + x * {product} - v / ({product}); }}",
        params.join(", ")
    );
    let (depth, code) = on_rustc_stack(move || {
        let file = emitted(&src);
        (max_expr_depth(&file), prettyplease::unparse(&file))
    });
    // The deepest expression a model of its own writes (a few levels per construct, bound
    // at cse's MAX_INLINE_DEPTH) stays far below the thousands rustc fails at.
    assert!(depth <= 200, "emitted expression {depth} levels deep");
    // And every chain is short: the longest run of one operator, as written out.
    let longest = code
        .split(['(', ')', ';', '{', '}', ','])
        .map(|piece| piece.matches(" + ").count() + piece.matches(" - ").count())
        .max()
        .unwrap_or(0);
    assert!(
        longest < MAX_CHAIN,
        "a chain of {longest} `+`/`-` in one expression"
    );
}

// ---- item 8: work linear in the size of the input ----

#[test]
fn include_cycle_is_one_error_found_at_once() {
    // Guards: a file including itself three times was read ~3^9 times, giving millions of
    // identical errors.
    let mut reads = 0;
    let mut resolve = |p: &str| {
        reads += 1;
        assert_eq!(p, "self.ctc");
        Ok(tokens(
            r#"include "self.ctc"; include "self.ctc"; include "self.ctc";"#,
        ))
    };
    let src = tokens(r#"include "self.ctc"; model T { states { x } der(x) == -x; }"#);
    let errs = match codegen::derive_source(src, &mut resolve) {
        Ok(_) => panic!("an include cycle was accepted"),
        Err(d) => d,
    };
    assert_eq!(reads, 1, "the file is read once");
    assert_eq!(errs.count(), 1, "{errs}");
    assert!(errs.list()[0].message.contains("include cycle"), "{errs}");
}

/// The number of child references stored in the graph: the memory its nodes take.
fn stored_children(g: &Graph) -> usize {
    (0..g.len())
        .map(|i| g.children(ExprId::from_index(i)).len())
        .sum()
}

#[test]
fn long_polynomial_is_collected_once() {
    // Guards: a sum of n terms was built one term at a time, storing every partial sum
    // (n²/2 child references: 32 million for 8,000 terms).
    let n = 4000;
    let poly: Vec<String> = (0..n)
        .map(|i| format!("{}.25 * x^{}", i + 1, i + 2))
        .collect();
    let src = oscillator(&format!("der(v) == {}", poly.join(" + ")));
    let sys = derive(&src).unwrap_or_else(|d| panic!("{d}"));
    let stored = stored_children(&sys.lowered.graph);
    assert!(
        stored < 20 * n,
        "{stored} child references for a polynomial of {n} terms"
    );
}

#[test]
fn undefined_name_in_many_lets_is_compared_with_the_names_once() {
    // Guards: a name undefined in each of n `let`s was compared ("did you mean") with all n
    // declared names at every use: n² comparisons, a minute for 7,500 `let`s (found by the
    // fuzzer). Every use is still reported, each with the same suggestion.
    let n = 3000;
    let mut lets = String::from("let z0 = x;");
    for i in 1..n {
        lets.push_str(&format!(" let z{i} = z{} * 0.5 + mas;", i - 1));
    }
    let src = format!(
        "model T {{ params {{ mass }} states {{ x }} {lets} der(x) == -z{}; }}",
        n - 1
    );
    let before = codegen::lower::names_compared();
    let errs = errors(&src);
    let compared = codegen::lower::names_compared() - before;
    assert_eq!(errs.len(), n - 1);
    assert!(
        errs.iter()
            .all(|e| e.contains("`mas` is not defined: did you mean `mass`?")),
        "{}",
        errs[0]
    );
    assert!(
        compared < 4 * n as u64,
        "{compared} name comparisons for {n} `let`s"
    );
}

#[test]
fn long_sum_in_a_let_chain_is_not_copied_into_every_let() {
    // Guards: `let a_i = a_(i-1) * 0.9 + x;` after a `let` holding a polynomial of m terms
    // distributed the 0.9 over the polynomial and merged it into every later sum: n m terms
    // stored (35 s for m = 3,643 and 8,200 `let`s, found by the fuzzer). A long sum stays one
    // term of the sums it is part of.
    let (m, n) = (2000, 3000);
    let poly: Vec<String> = (0..m)
        .map(|i| format!("{}.25 * x^{}", i + 1, i + 2))
        .collect();
    let mut lets = format!("let a0 = {};", poly.join(" + "));
    for i in 1..n {
        lets.push_str(&format!(" let a{i} = a{} * 0.9 + x;", i - 1));
    }
    let src = format!("model T {{ states {{ x }} {lets} der(x) == -a{}; }}", n - 1);
    let stored = on_rustc_stack(move || {
        let sys = derive(&src).unwrap_or_else(|d| panic!("{d}"));
        stored_children(&sys.lowered.graph)
    });
    assert!(
        stored < 20 * (m + n),
        "{stored} child references for a polynomial of {m} terms and {n} `let`s"
    );
}

#[test]
fn doubling_fn_chain_is_inlined_once_per_argument() {
    // Guards: `f_k(x) = f_{k-1}(x) ∘ f_{k-1}(x)` was inlined 2^k times (depth 30: a billion).
    let mut fns = String::from("fn f0(x) { sin(x) + x }");
    for k in 1..=30 {
        fns.push_str(&format!(" fn f{k}(x) {{ f{}(x) + f{}(x) }}", k - 1, k - 1));
    }
    let src = format!("model T {{ {fns} states {{ x }} der(x) == -f30(x); }}");
    let sys = derive(&src).unwrap_or_else(|d| panic!("{d}"));
    assert!(
        sys.lowered.graph.len() < 200,
        "{} graph nodes",
        sys.lowered.graph.len()
    );
    // The product form of issue 9 overflows its coefficient 2^(2^k): one error, not a hang.
    let mut fns = String::from("fn f0(x) { x + x }");
    for k in 1..=30 {
        fns.push_str(&format!(" fn f{k}(x) {{ f{}(x) * f{}(x) }}", k - 1, k - 1));
    }
    let src = format!("model T {{ {fns} states {{ x }} der(x) == -f30(x); }}");
    rejected_with(&src, "overflow");
}

/// Guards the copies of a binding in several branches of one switch (`scopes` in
/// codegen/src/emit/walk.rs): the derivative of nested `if`s uses each level's inner derivative
/// in its `> 0` branch and in its zero branch (the mean of the one-sided derivatives), and
/// writing it in both at every level wrote 2^depth copies (the expansion of 256 levels in
/// `nesting_beyond_the_limit_is_one_diagnostic` did not finish). The emitted code must grow
/// about linearly with the depth.
#[test]
fn nested_switch_bindings_are_not_copied_exponentially() {
    let size = |k: usize| {
        let mut e = String::from("x");
        for _ in 0..k {
            e = format!("if x > 0 {{ 2 * atan({e}) }} else {{ x }}");
        }
        let src = oscillator(&format!("der(v) == {e}"));
        on_rustc_stack(move || expand_and_format(tokens(&src))).len()
    };
    let (a, b) = (size(8), size(16));
    // Linear growth doubles the depth-dependent part; 2^depth copies would multiply it by 256.
    assert!(b < 3 * a, "depth 8: {a} bytes, depth 16: {b} bytes");
}
