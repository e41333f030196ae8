//! The cases: the shipped models and the edge-case corpus verbatim, then seeded mutants of them
//! (tokens deleted, swapped, duplicated; identifiers replaced; extreme numbers; operators
//! swapped; deep nesting, long sums and chains generated). Case `(seed, index)` is a pure
//! function of the seed, the index and the files, so every failure reproduces.

use crate::tokens::{Kind, Tok, lex, render};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Rust keywords (strict, reserved and weak), all of which a mutant may use as a name.
pub const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub",
    "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "gen", "macro",
    "override", "priv", "try", "typeof", "unsized", "virtual", "yield", "union", "raw",
];

/// Names from Rust's prelude, primitive types and the emitted code's own vocabulary.
pub const PRELUDE_NAMES: &[&str] = &[
    "Some",
    "None",
    "Ok",
    "Err",
    "Self",
    "f64",
    "f32",
    "str",
    "usize",
    "u32",
    "i32",
    "bool",
    "char",
    "String",
    "Vec",
    "Option",
    "Result",
    "Box",
    "Default",
    "Clone",
    "Copy",
    "Fn",
    "core",
    "std",
    "alloc",
    "nalgebra",
    "ctc_runtime",
    "SVector",
    "SMatrix",
    "Model",
    "ModelInfo",
    "ParamError",
    "N",
    "NU",
    "NY",
    "NP",
    "INFO",
    "STATES",
    "NAMES",
    "UNIT_ROWS",
    "OTHER_ROWS",
    "OTHER_COLS",
    "from_array",
    "rhs",
    "validate",
    "Params",
    "solve_mass",
];

/// Names shaped like the emitted code's locals (temporaries, derivatives, arguments).
pub const EMITTED_NAMES: &[&str] = &[
    "_t0", "_t1", "_t2", "_t10", "_t99", "_m", "_r", "_dr", "_d_x", "_d_v", "_d_y", "_d_vy1",
    "_d__t0", "p", "x", "u", "out", "_", "__", "_x", "_0", "_p", "_u", "v", "a",
];

/// The DSL's own words.
pub const DSL_WORDS: &[&str] = &[
    "der", "model", "params", "states", "inputs", "unknowns", "require", "let", "const", "fn",
    "include", "speed", "group", "if", "else", "sin", "cos", "tan", "atan", "exp", "ln", "sqrt",
    "abs", "sign",
];

/// Identifiers that differ only in Unicode normalisation, and other non-ASCII names.
pub const UNICODE_NAMES: &[&str] = &["caf\u{e9}", "cafe\u{301}", "\u{3a9}", "\u{2126}", "\u{3b1}"];

/// Extreme and ordinary numbers (a leading `-` becomes a unary minus).
pub const NUMBERS: &[&str] = &[
    "0",
    "0.0",
    "-0",
    "-0.0",
    "1",
    "2",
    "-1",
    "0.5",
    "1e308",
    "1e-308",
    "1e400",
    "5e-324",
    "1.7976931348623157e308",
    "99999999999999999999",
    "2147483647",
    "2147483648",
    "10000000000",
    "-10000000000",
    "4294967296",
    "1e15",
    "1e200",
    "1e-200",
];

const OPERATORS: &[&str] = &["+", "-", "*", "/", "^"];

/// One case's starting point: a model file.
#[derive(Clone, Debug)]
pub struct Base {
    /// File name (`estm.ctc`, `param_t0.ctc`).
    pub name: String,
    /// Source text.
    pub text: String,
    toks: Vec<Tok>,
    names: Vec<String>,
    /// 0: the first directory (the shipped models), 1: the others (the corpus), 2: synthetic.
    group: u8,
}

impl Base {
    fn new(name: String, text: String, toks: Vec<Tok>, group: u8) -> Base {
        let mut names: Vec<String> = toks
            .iter()
            .filter(|t| t.kind == Kind::Ident && !DSL_WORDS.contains(&t.text.as_str()))
            .map(|t| t.text.clone())
            .collect();
        names.sort();
        names.dedup();
        Base {
            name,
            text,
            toks,
            names,
            group,
        }
    }
}

/// Models too large to keep as files, built here: the resource cases of issue 9 (item 7's
/// stack depths, item 8's polynomial and doubling `fn` chain), each somewhat past the size
/// that broke the engine.
pub fn synthetic() -> Vec<(String, String)> {
    let model = |e: String| {
        format!("pub model Synthetic {{ params {{ k }} states {{ x }} der(x) == -k * {e}; }}")
    };
    let mut v = vec![
        (
            "synthetic:parens_5000".to_string(),
            model(format!("{}x{}", "(".repeat(5000), ")".repeat(5000))),
        ),
        (
            "synthetic:sin_4500".into(),
            model(format!("{}x{}", "sin(".repeat(4500), ")".repeat(4500))),
        ),
        // The deepest nesting the parser accepts (`codegen::parse::MAX_NESTING`), so that it
        // is compiled and compared in every run, not only rejected beyond it.
        (
            "synthetic:sin_256".into(),
            model(format!("{}x{}", "sin(".repeat(256), ")".repeat(256))),
        ),
        (
            "synthetic:if_256".into(),
            model((0..256).fold("x".to_string(), |e, i| {
                format!("if x > {i} {{ 2 * {e} }} else {{ x * 0.5 }}")
            })),
        ),
        (
            "synthetic:sum_12000".into(),
            model(join(12000, |_| "x".into(), " + ")),
        ),
        (
            "synthetic:product_5000".into(),
            model(join(5000, |_| "x".into(), " * ")),
        ),
        (
            "synthetic:unary_minus_12000".into(),
            model(format!("({}x)", "- ".repeat(12000))),
        ),
        (
            "synthetic:power_tower_2500".into(),
            model(format!("({})", join(2500, |_| "x".into(), "^"))),
        ),
        (
            "synthetic:polynomial_8000".into(),
            model(format!(
                "({})",
                join(8000, |i| format!("{}*x^{}", i + 1, i + 1), " + ")
            )),
        ),
    ];
    let lets = join(
        9000,
        |i| match i {
            0 => "let a0 = x;".into(),
            _ => format!("let a{i} = a{} * 0.5 + x;", i - 1),
        },
        " ",
    );
    v.push((
        "synthetic:let_chain_9000".into(),
        format!(
            "pub model Synthetic {{ params {{ k }} states {{ x }} {lets} der(x) == -k * a8999; }}"
        ),
    ));
    let fns = join(
        31,
        |i| match i {
            0 => "fn f0(a) { a * a }".into(),
            _ => format!("fn f{i}(a) {{ sin(f{}(a)) + f{}(a) * a }}", i - 1, i - 1),
        },
        " ",
    );
    v.push((
        "synthetic:fn_doubling_30".into(),
        format!(
            "{fns} pub model Synthetic {{ params {{ k }} states {{ x }} der(x) == -k * f30(x); }}"
        ),
    ));
    v
}

/// The files the fuzzer works from: model bases, and every file by name for `include`.
#[derive(Clone, Debug)]
pub struct Corpus {
    /// The files that define a model, shipped models first, then the corpus, each sorted, then
    /// the [`synthetic`] ones.
    pub bases: Vec<Base>,
    /// Every `.ctc` file by file name, for the include resolver.
    pub files: BTreeMap<String, String>,
}

/// The default directories: the workspace's `models/` and this crate's `corpus/`.
pub fn default_dirs() -> Vec<PathBuf> {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    vec![here.join("../models"), here.join("corpus")]
}

impl Corpus {
    /// Reads every `.ctc` file of `dirs` (later directories must not reuse a file name).
    pub fn load(dirs: &[PathBuf]) -> Result<Corpus, String> {
        let mut bases = Vec::new();
        let mut files = BTreeMap::new();
        for (d, dir) in dirs.iter().enumerate() {
            let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
                .map_err(|e| format!("cannot list {}: {e}", dir.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "ctc"))
                .collect();
            paths.sort();
            for path in paths {
                let name = path
                    .file_name()
                    .map(|f| f.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
                let toks = lex(&text).ok_or_else(|| format!("{} does not lex", path.display()))?;
                if files.insert(name.clone(), text.clone()).is_some() {
                    return Err(format!("two corpus files are called {name}"));
                }
                if toks
                    .iter()
                    .any(|t| t.kind == Kind::Ident && t.text == "model")
                {
                    bases.push(Base::new(name, text, toks, u8::from(d > 0)));
                }
            }
        }
        for (name, text) in synthetic() {
            let toks = lex(&text).ok_or_else(|| format!("{name} does not lex"))?;
            bases.push(Base::new(name, text, toks, 2));
        }
        if bases.is_empty() {
            return Err("no model files found".into());
        }
        Ok(Corpus { bases, files })
    }

    /// The default corpus ([`default_dirs`]).
    pub fn shipped() -> Result<Corpus, String> {
        Corpus::load(&default_dirs())
    }

    /// Builds case `index` of the run with `seed`.
    pub fn case(&self, seed: u64, index: u64) -> Case {
        let nb = self.bases.len() as u64;
        if index < nb {
            let b = &self.bases[index as usize];
            return Case {
                seed,
                index,
                base: b.name.clone(),
                mutations: vec![],
                source: b.text.clone(),
            };
        }
        let mut rng = case_rng(seed, index);
        // 45 % shipped models, 52 % corpus (small, covering the corners), 3 % synthetic (slow).
        let w = rng.random_range(0..100);
        let group = match w {
            0..45 => 0,
            45..97 => 1,
            _ => 2,
        };
        let of: Vec<&Base> = self.bases.iter().filter(|b| b.group == group).collect();
        let b = if of.is_empty() {
            &self.bases[rng.random_range(0..self.bases.len())]
        } else {
            of[rng.random_range(0..of.len())]
        };
        let mut toks = b.toks.clone();
        let mut mutations = Vec::new();
        let n = 1 + (rng.random::<f64>().powi(2) * 4.0) as usize;
        for _ in 0..n {
            if let Some(m) = mutate(&mut rng, &mut toks, b) {
                mutations.push(m);
            }
        }
        Case {
            seed,
            index,
            base: b.name.clone(),
            mutations,
            source: render(&toks),
        }
    }
}

/// The random number generator of case `index`: one ChaCha stream per index.
pub fn case_rng(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// One generated case.
#[derive(Clone, Debug)]
pub struct Case {
    /// The run's seed.
    pub seed: u64,
    /// The case's index in the run.
    pub index: u64,
    /// The base file it was made from.
    pub base: String,
    /// What was done to the base, each with a snippet of the result around the change.
    pub mutations: Vec<String>,
    /// The case's source text (includes are resolved against the corpus files).
    pub source: String,
}

fn pick<'a>(rng: &mut ChaCha8Rng, xs: &[&'a str]) -> &'a str {
    xs[rng.random_range(0..xs.len())]
}

/// A short rendering of `toks[at - 8 .. at + len + 8]`, long middles elided.
fn context(toks: &[Tok], at: usize, len: usize) -> String {
    let lo = at.saturating_sub(8);
    let hi = (at + len + 8).min(toks.len());
    let s = render(&toks[lo..hi]).replace('\n', " ");
    abbreviate(&s, 240)
}

/// `s` shortened to about `max` characters, the middle replaced by `…`.
pub fn abbreviate(s: &str, max: usize) -> String {
    let chars: Vec<char> = s.chars().collect();
    if chars.len() <= max {
        return s.to_string();
    }
    let h = max / 2;
    let head: String = chars[..h].iter().collect();
    let tail: String = chars[chars.len() - h..].iter().collect();
    format!("{head} … ({} chars) … {tail}", chars.len() - 2 * h)
}

fn non_delim(rng: &mut ChaCha8Rng, toks: &[Tok]) -> Option<usize> {
    (0..16)
        .map(|_| rng.random_range(0..toks.len()))
        .find(|&i| !toks[i].is_delim())
}

fn lex_tokens(s: &str) -> Vec<Tok> {
    lex(s).unwrap_or_default()
}

/// Applies one random mutation; a description with context, or `None` if none applied.
fn mutate(rng: &mut ChaCha8Rng, toks: &mut Vec<Tok>, base: &Base) -> Option<String> {
    if toks.is_empty() {
        return None;
    }
    let w: u32 = rng.random_range(0..100);
    match w {
        0..15 => {
            let i = non_delim(rng, toks)?;
            let len = rng.random_range(1..=3usize).min(toks.len() - i);
            let len = (0..len).take_while(|k| !toks[i + k].is_delim()).count();
            let gone = render(&toks[i..i + len]);
            toks.drain(i..i + len);
            Some(format!(
                "deleted `{}`: {}",
                gone.trim(),
                context(toks, i, 0)
            ))
        }
        15..25 => {
            let i = non_delim(rng, toks)?;
            let j = non_delim(rng, toks)?;
            toks.swap(i, j);
            Some(format!(
                "swapped `{}` and `{}`: {}",
                toks[j].text,
                toks[i].text,
                context(toks, i.min(j), 1)
            ))
        }
        25..35 => {
            let i = non_delim(rng, toks)?;
            let len = rng.random_range(1..=5usize).min(toks.len() - i);
            let len = (0..len).take_while(|k| !toks[i + k].is_delim()).count();
            let copy: Vec<Tok> = toks[i..i + len].to_vec();
            toks.splice(i..i, copy);
            Some(format!(
                "duplicated {len} tokens: {}",
                context(toks, i, 2 * len)
            ))
        }
        35..60 => {
            let idents: Vec<usize> = (0..toks.len())
                .filter(|&i| toks[i].kind == Kind::Ident)
                .collect();
            let &i = idents.get(rng.random_range(0..idents.len().max(1)))?;
            let new = match rng.random_range(0..6) {
                0 => pick(rng, RUST_KEYWORDS).to_string(),
                1 => pick(rng, PRELUDE_NAMES).to_string(),
                2 | 3 => pick(rng, EMITTED_NAMES).to_string(),
                4 => pick(rng, DSL_WORDS).to_string(),
                _ => {
                    if rng.random_bool(0.3) {
                        pick(rng, UNICODE_NAMES).to_string()
                    } else {
                        base.names[rng.random_range(0..base.names.len())].clone()
                    }
                }
            };
            let old = toks[i].text.clone();
            let new_tok = lex_tokens(&new);
            if new_tok.len() != 1 {
                return None;
            }
            // Often a consistent rename, which keeps the model valid under a hostile name.
            if rng.random_bool(0.5) {
                for t in toks.iter_mut() {
                    if t.kind == Kind::Ident && t.text == old {
                        *t = new_tok[0].clone();
                    }
                }
                Some(format!("renamed `{old}` to `{new}` everywhere"))
            } else {
                toks[i] = new_tok[0].clone();
                Some(format!(
                    "replaced `{old}` by `{new}`: {}",
                    context(toks, i, 1)
                ))
            }
        }
        60..75 => {
            let nums: Vec<usize> = (0..toks.len()).filter(|&i| toks[i].is_number()).collect();
            let &i = nums.get(rng.random_range(0..nums.len().max(1)))?;
            let new = pick(rng, NUMBERS);
            let old = toks[i].text.clone();
            let rep = lex_tokens(new);
            let len = rep.len();
            toks.splice(i..i + 1, rep);
            Some(format!(
                "number `{old}` to `{new}`: {}",
                context(toks, i, len)
            ))
        }
        75..85 => {
            let ops: Vec<usize> = (0..toks.len())
                .filter(|&i| {
                    matches!(toks[i].kind, Kind::Punct { joint: false })
                        && OPERATORS.contains(&toks[i].text.as_str())
                })
                .collect();
            let &i = ops.get(rng.random_range(0..ops.len().max(1)))?;
            let old = toks[i].text.clone();
            toks[i] = Tok::punct(pick(rng, OPERATORS));
            Some(format!(
                "operator `{old}` to `{}`: {}",
                toks[i].text,
                context(toks, i, 1)
            ))
        }
        _ => structural(rng, toks, base),
    }
}

/// A size from a log-uniform distribution over `1..=max`.
fn size(rng: &mut ChaCha8Rng, max: usize) -> usize {
    let s = (rng.random::<f64>() * (max as f64).ln()).exp() as usize;
    s.clamp(1, max)
}

/// Positions of identifiers that stand as operands inside the model body.
fn operand_sites(toks: &[Tok]) -> Vec<usize> {
    let Some(body) = model_body(toks) else {
        return vec![];
    };
    (body + 1..toks.len().saturating_sub(1))
        .filter(|&k| {
            toks[k].kind == Kind::Ident
                && !DSL_WORDS.contains(&toks[k].text.as_str())
                && toks[k + 1].kind != Kind::Open
                && ["+", "-", "*", "/", "^", "(", "="].contains(&toks[k - 1].text.as_str())
        })
        .collect()
}

/// The index of the `{` that opens the model body.
fn model_body(toks: &[Tok]) -> Option<usize> {
    let m = toks
        .iter()
        .position(|t| t.kind == Kind::Ident && t.text == "model")?;
    (m..toks.len()).find(|&i| toks[i].kind == Kind::Open && toks[i].text == "{")
}

fn join(n: usize, piece: impl Fn(usize) -> String, sep: &str) -> String {
    let mut s = String::new();
    for i in 0..n {
        if i > 0 {
            s.push_str(sep);
        }
        s.push_str(&piece(i));
    }
    s
}

/// Replaces an operand `v` by a generated large expression around it (or adds a chain of
/// `let`s, `fn`s or a self-include).
fn structural(rng: &mut ChaCha8Rng, toks: &mut Vec<Tok>, base: &Base) -> Option<String> {
    let sites = operand_sites(toks);
    let &k = sites.get(rng.random_range(0..sites.len().max(1)))?;
    let v = toks[k].text.clone();
    let kind = rng.random_range(0..11);
    let (what, expr, prefix, body_prefix) = large_expression(rng, kind, &v, base);
    let rep = lex_tokens(&expr);
    let len = rep.len();
    toks.splice(k..k + 1, rep);
    let at = context(toks, k, len.min(4));
    if !body_prefix.is_empty() {
        let b = model_body(toks)?;
        toks.splice(b + 1..b + 1, lex_tokens(&body_prefix));
    }
    if !prefix.is_empty() {
        toks.splice(0..0, lex_tokens(&prefix));
    }
    Some(format!("{what} at `{v}`: {at}"))
}

/// The generated large expression of [`structural`]'s `kind` (0–10) around the operand `v`:
/// its description, the expression, a prefix for the file (`fn`s, includes) and one for the
/// model body (`let`s).
fn large_expression(
    rng: &mut ChaCha8Rng,
    kind: u32,
    v: &str,
    base: &Base,
) -> (String, String, String, String) {
    let v = v.to_string();
    match kind {
        0 => {
            let d = size(rng, 6000);
            (
                format!("{d} nested parentheses"),
                format!("{}{v}{}", "(".repeat(d), ")".repeat(d)),
                String::new(),
                String::new(),
            )
        }
        1 => {
            let d = size(rng, 5000);
            let f = pick(rng, &["sin", "cos", "atan", "abs", "sqrt", "exp", "ln"]);
            (
                format!("{d} nested `{f}(`"),
                format!("{}{v}{}", format!("{f}(").repeat(d), ")".repeat(d)),
                String::new(),
                String::new(),
            )
        }
        2 => {
            let n = size(rng, 12000);
            (
                format!("sum of {n} terms `{v}`"),
                format!("({})", join(n, |_| v.clone(), " + ")),
                String::new(),
                String::new(),
            )
        }
        3 => {
            let n = size(rng, 6000);
            (
                format!("product of {n} factors `{v}`"),
                format!("({})", join(n, |_| v.clone(), " * ")),
                String::new(),
                String::new(),
            )
        }
        4 => {
            let n = size(rng, 12000);
            (
                format!("{n} unary minus"),
                format!("({}{v})", "- ".repeat(n)),
                String::new(),
                String::new(),
            )
        }
        5 => {
            let n = size(rng, 3000);
            (
                format!("power tower of {n} `{v}`"),
                format!("({})", join(n, |_| v.clone(), "^")),
                String::new(),
                String::new(),
            )
        }
        6 => {
            let n = size(rng, 10000);
            (
                format!("polynomial of {n} distinct terms in `{v}`"),
                format!(
                    "({})",
                    join(n, |i| format!("{}*{v}^{}", i + 1, i + 1), " + ")
                ),
                String::new(),
                String::new(),
            )
        }
        7 => {
            let n = size(rng, 10000);
            let lets = join(
                n,
                |i| {
                    if i == 0 {
                        format!("let zz0 = {v};")
                    } else {
                        format!("let zz{i} = zz{} * 0.5 + {v};", i - 1)
                    }
                },
                " ",
            );
            (
                format!("chain of {n} `let`s"),
                format!("zz{}", n - 1),
                String::new(),
                lets,
            )
        }
        8 => {
            let d = size(rng, 36);
            let fns = join(
                d + 1,
                |i| {
                    if i == 0 {
                        "fn ff0(a) { a * a }".to_string()
                    } else {
                        format!("fn ff{i}(a) {{ sin(ff{}(a)) + ff{}(a) * a }}", i - 1, i - 1)
                    }
                },
                " ",
            );
            (
                format!("doubling `fn` chain of depth {d}"),
                format!("ff{d}({v})"),
                fns,
                String::new(),
            )
        }
        9 => {
            let d = size(rng, 3000);
            let mut s = String::new();
            for _ in 0..d {
                s.push_str(&format!("if {v} > 0 {{ 2 * "));
            }
            s.push_str(&v);
            for _ in 0..d {
                s.push_str(&format!(" }} else {{ {v} }}"));
            }
            (
                format!("{d} nested `if`s"),
                format!("({s})"),
                String::new(),
                String::new(),
            )
        }
        _ => {
            let n = size(rng, 8);
            (
                format!("includes itself {n} times"),
                v.clone(),
                format!("include \"{}\"; ", base.name).repeat(n),
                String::new(),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Guards reproducibility: a case is a pure function of (seed, index).
    #[test]
    fn case_is_a_function_of_seed_and_index() {
        let c = Corpus::shipped().unwrap();
        for i in [0, 3, 100, 1234] {
            assert_eq!(c.case(7, i).source, c.case(7, i).source);
        }
        assert_ne!(c.case(7, 500).source, c.case(8, 500).source);
    }
}
