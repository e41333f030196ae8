//! A flat token list over DSL source text (delimiters as their own tokens), so mutations can
//! delete, swap and duplicate single tokens and the result renders back to text.

use proc_macro2::{Delimiter, Spacing, TokenStream, TokenTree};
use std::str::FromStr;

/// What a token is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// An identifier or keyword.
    Ident,
    /// A punctuation character; `joint` when it is glued to the next one (`=` of `==`).
    Punct {
        /// Whether the next token follows without a space.
        joint: bool,
    },
    /// A number or string literal.
    Lit,
    /// An opening delimiter.
    Open,
    /// A closing delimiter.
    Close,
}

/// One token: its text and kind.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Tok {
    /// The token as written (a doc comment appears as its `doc = "…"` attribute).
    pub text: String,
    /// Its kind.
    pub kind: Kind,
}

impl Tok {
    /// An identifier token.
    pub fn ident(s: &str) -> Tok {
        Tok {
            text: s.to_string(),
            kind: Kind::Ident,
        }
    }

    /// A literal token.
    pub fn lit(s: &str) -> Tok {
        Tok {
            text: s.to_string(),
            kind: Kind::Lit,
        }
    }

    /// A single (not joint) punctuation token.
    pub fn punct(s: &str) -> Tok {
        Tok {
            text: s.to_string(),
            kind: Kind::Punct { joint: false },
        }
    }

    /// Whether this token is a delimiter (mutations keep delimiters balanced).
    pub fn is_delim(&self) -> bool {
        matches!(self.kind, Kind::Open | Kind::Close)
    }

    /// Whether this is a number literal.
    pub fn is_number(&self) -> bool {
        self.kind == Kind::Lit && self.text.starts_with(|c: char| c.is_ascii_digit())
    }
}

/// Splits source text into flat tokens; `None` if it does not tokenize.
pub fn lex(src: &str) -> Option<Vec<Tok>> {
    let ts = TokenStream::from_str(src).ok()?;
    let mut out = Vec::new();
    flatten(ts, &mut out);
    Some(out)
}

// Iterative, so a deeply nested case does not overflow the fuzzer's own stack.
fn flatten(ts: TokenStream, out: &mut Vec<Tok>) {
    let mut stack: Vec<(proc_macro2::token_stream::IntoIter, &'static str)> =
        vec![(ts.into_iter(), "")];
    while let Some((iter, close)) = stack.last_mut() {
        let Some(t) = iter.next() else {
            if !close.is_empty() {
                out.push(Tok {
                    text: (*close).into(),
                    kind: Kind::Close,
                });
            }
            stack.pop();
            continue;
        };
        match t {
            TokenTree::Ident(i) => out.push(Tok::ident(&i.to_string())),
            TokenTree::Literal(l) => out.push(Tok::lit(&l.to_string())),
            TokenTree::Punct(p) => out.push(Tok {
                text: p.as_char().to_string(),
                kind: Kind::Punct {
                    joint: p.spacing() == Spacing::Joint,
                },
            }),
            TokenTree::Group(g) => {
                let (o, c) = match g.delimiter() {
                    Delimiter::Parenthesis => ("(", ")"),
                    Delimiter::Brace => ("{", "}"),
                    Delimiter::Bracket => ("[", "]"),
                    Delimiter::None => ("", ""),
                };
                if !o.is_empty() {
                    out.push(Tok {
                        text: o.into(),
                        kind: Kind::Open,
                    });
                }
                stack.push((g.stream().into_iter(), c));
            }
        }
    }
}

/// Renders tokens as source text that lexes back to the same tokens (one statement a line).
pub fn render(toks: &[Tok]) -> String {
    let mut s = String::new();
    for t in toks {
        s.push_str(&t.text);
        match t.kind {
            Kind::Punct { joint: true } => {}
            Kind::Punct { .. } if t.text == ";" => s.push('\n'),
            Kind::Open if t.text == "{" => s.push('\n'),
            Kind::Close if t.text == "}" || t.text == "]" => s.push('\n'),
            _ => s.push(' '),
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    // Guards that rendering keeps `==` glued and round-trips through the lexer.
    #[test]
    fn render_round_trips_through_lex() {
        let src = "/// doc\npub model M { params { a } states { x } der(x) == -a * x^2; }";
        let toks = lex(src).unwrap();
        assert_eq!(lex(&render(&toks)).unwrap(), toks);
    }
}
