//! A cursor over one level of a token stream, with the look-ahead and recovery the parser
//! needs (skip to the next `;`, doc comments, source text of a span).

use super::expr::{STATEMENT_KEYWORDS, string_literal};
use crate::diag::Diagnostics;
use proc_macro2::{Delimiter, Ident, Spacing, Span, TokenStream, TokenTree};

/// A cursor over one level of a token stream.
pub(super) struct Cursor {
    pub(super) toks: Vec<TokenTree>,
    pub(super) pos: usize,
    /// The nesting level of the expression being parsed (see [`MAX_NESTING`]).
    pub(super) depth: u32,
}

impl Cursor {
    pub(super) fn new(ts: TokenStream) -> Self {
        Self::nested(ts, 0)
    }

    /// A cursor over a group inside an expression at nesting level `depth`.
    pub(super) fn nested(ts: TokenStream, depth: u32) -> Self {
        Self {
            toks: ts.into_iter().collect(),
            pos: 0,
            depth,
        }
    }

    pub(super) fn at_end(&self) -> bool {
        self.pos >= self.toks.len()
    }

    pub(super) fn peek(&self) -> Option<&TokenTree> {
        self.toks.get(self.pos)
    }

    pub(super) fn next(&mut self) -> Option<TokenTree> {
        let t = self.toks.get(self.pos).cloned();
        if t.is_some() {
            self.pos += 1;
        }
        t
    }

    /// The span of the next token, or of the last one at the end.
    pub(super) fn span(&self) -> Span {
        self.toks
            .get(self.pos)
            .or_else(|| self.toks.last())
            .map_or_else(Span::call_site, |t| t.span())
    }

    /// The span of the previous token.
    pub(super) fn span_prev(&self) -> Span {
        self.toks
            .get(self.pos.saturating_sub(1))
            .map_or_else(Span::call_site, |t| t.span())
    }

    pub(super) fn peek_ident(&self, name: &str) -> bool {
        matches!(self.peek(), Some(TokenTree::Ident(i)) if i == name)
    }

    pub(super) fn peek2_is_brace(&self) -> bool {
        matches!(self.toks.get(self.pos + 1), Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace)
    }

    /// Whether a `require` statement starts here: the word `require` not followed by an
    /// operator, `=`, `,`, `;` or the end (then it is a name, e.g. a parameter `require`, in
    /// an equation or a block's value).
    pub(super) fn peek_require(&self) -> bool {
        self.peek_ident("require")
            && match self.toks.get(self.pos + 1) {
                None => false,
                Some(TokenTree::Punct(p)) => p.as_char() == '-',
                Some(_) => true,
            }
    }

    pub(super) fn peek2_is_ident(&self) -> bool {
        matches!(self.toks.get(self.pos + 1), Some(TokenTree::Ident(_)))
    }

    pub(super) fn eat_ident(&mut self, name: &str) -> bool {
        if self.peek_ident(name) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    pub(super) fn peek_punct(&self, ch: char) -> bool {
        matches!(self.peek(), Some(TokenTree::Punct(p)) if p.as_char() == ch)
    }

    pub(super) fn peek_punct2(&self, a: char, b: char) -> bool {
        matches!(self.peek(), Some(TokenTree::Punct(p)) if p.as_char() == a && p.spacing() == Spacing::Joint)
            && matches!(self.toks.get(self.pos + 1), Some(TokenTree::Punct(p)) if p.as_char() == b)
    }

    /// Whether `..` (of `a..=b` or a mistaken `a..b`) is at the cursor.
    pub(super) fn peek_dotdot(&self) -> bool {
        self.peek_punct2('.', '.')
    }

    /// Eats `..=` if it is at the cursor.
    pub(super) fn eat_dotdoteq(&mut self) -> bool {
        let eq =
            matches!(self.toks.get(self.pos + 2), Some(TokenTree::Punct(p)) if p.as_char() == '=');
        if self.peek_dotdot() && eq {
            self.pos += 3;
            true
        } else {
            false
        }
    }

    pub(super) fn peek_eqeq(&self) -> bool {
        self.peek_punct2('=', '=')
    }

    pub(super) fn eat_punct(&mut self, ch: char) -> bool {
        if self.peek_punct(ch) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    pub(super) fn ident(&mut self, diags: &mut Diagnostics, what: &str) -> Option<Ident> {
        match self.peek() {
            Some(TokenTree::Ident(i)) => {
                let i = i.clone();
                self.pos += 1;
                Some(i)
            }
            _ => {
                let s = self.span();
                diags.error(s, format!("expected {what}"));
                None
            }
        }
    }

    pub(super) fn expect_semi(&mut self, diags: &mut Diagnostics, what: &str) {
        if !self.eat_punct(';') {
            let s = self.span_prev();
            diags.error(s, format!("expected `;` {what}"));
            self.skip_statement();
        }
    }

    /// Whether the statement at the cursor (up to the next `;` at this level) contains `=`.
    pub(super) fn statement_has_eq(&self) -> bool {
        self.toks[self.pos.min(self.toks.len())..]
            .iter()
            .take_while(|t| !matches!(t, TokenTree::Punct(p) if p.as_char() == ';'))
            .any(|t| matches!(t, TokenTree::Punct(p) if p.as_char() == '='))
    }

    /// Ends a statement whose value has been parsed: eats its `;`. If the `;` is missing, says
    /// so at the last token of `what`, and skips the rest only if it does not look like the
    /// next statement (a keyword, or a statement with `=`), so one missing `;` costs no more
    /// than one error and loses no following equation.
    pub(super) fn end_statement(&mut self, diags: &mut Diagnostics, what: &str) {
        if self.eat_punct(';') {
            return;
        }
        let s = self.span_prev();
        diags.error(
            s,
            format!("expected `;` after {what}: end every statement with `;`"),
        );
        let next_starts_statement =
            STATEMENT_KEYWORDS.iter().any(|k| self.peek_ident(k)) || self.statement_has_eq();
        if !next_starts_statement {
            self.skip_statement();
        }
    }

    /// Skips to just after the next `;` at this level (error recovery).
    pub(super) fn skip_statement(&mut self) {
        while let Some(t) = self.next() {
            if matches!(&t, TokenTree::Punct(p) if p.as_char() == ';') {
                break;
            }
        }
    }

    /// Doc comments (`#[doc = "..."]`) at the cursor, consumed.
    pub(super) fn docs(&mut self) -> Vec<String> {
        let mut out = Vec::new();
        while self.peek_punct('#') {
            let Some(TokenTree::Group(g)) = self.toks.get(self.pos + 1) else {
                break;
            };
            if g.delimiter() != Delimiter::Bracket {
                break;
            }
            let inner: Vec<TokenTree> = g.stream().into_iter().collect();
            if let [
                TokenTree::Ident(i),
                TokenTree::Punct(_),
                TokenTree::Literal(l),
            ] = &inner[..]
                && i == "doc"
                && let Some(s) = string_literal(l)
            {
                out.push(s.trim().to_string());
            }
            self.pos += 2;
        }
        out
    }

    /// The tokens from `start` to the cursor, as text.
    pub(super) fn text_since(&self, start: usize) -> String {
        let ts: TokenStream = self.toks[start..self.pos].iter().cloned().collect();
        ts.to_string()
    }
}
