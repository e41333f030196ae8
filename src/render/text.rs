//! Plain-text rendering for the terminal: aligned tables and number formatting.

/// A table of strings printed with aligned columns: numbers right-aligned, text left-aligned.
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headings.
    pub fn new(header: &[&str]) -> Self {
        Self {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// The table, each line indented by two spaces and ending in a newline.
    pub fn render(&self) -> String {
        let ncol = self.header.len();
        let width: Vec<usize> = (0..ncol)
            .map(|j| {
                std::iter::once(&self.header)
                    .chain(&self.rows)
                    .map(|r| r.get(j).map_or(0, |c| c.chars().count()))
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let numeric = |s: &str| s.parse::<f64>().is_ok() || s == "-";
        let mut out = String::new();
        for row in std::iter::once(&self.header).chain(&self.rows) {
            let mut line = String::new();
            for (j, w) in width.iter().enumerate() {
                let c = row.get(j).map_or("", String::as_str);
                let pad = w - c.chars().count();
                line.push_str("  ");
                if numeric(c) && !std::ptr::eq(row, &self.header) {
                    line.push_str(&" ".repeat(pad));
                    line.push_str(c);
                } else {
                    line.push_str(c);
                    line.push_str(&" ".repeat(pad));
                }
            }
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out
    }
}

/// `v` with `decimals` decimals, `-0` shown as `0`.
pub fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_owned()
    } else {
        s
    }
}

/// `v` with about `sig` significant digits: fixed notation for moderate magnitudes, else
/// scientific.
pub fn sig(v: f64, sig: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    if (-4..6).contains(&mag) {
        let decimals = (sig as i32 - 1 - mag).max(0) as usize;
        fixed(v, decimals)
    } else {
        format!("{v:.*e}", sig.saturating_sub(1))
    }
}

/// `v` with at most 6 significant digits and no trailing zeros (`3`, `3.2`, `1e-7`).
pub fn short(v: f64) -> String {
    let s = sig(v, 6);
    if s.contains('e') || !s.contains('.') {
        return s;
    }
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// `v` as a user would type it: Rust's shortest round-trip form, in scientific notation when
/// that is shorter than the plain one (`1e308`, not 309 digits; `1e-300`), else plain (`0.1`,
/// `100000`, `-3.5`).
pub fn num(v: f64) -> String {
    let plain = format!("{v}");
    let sci = format!("{v:e}");
    if plain.len() > 17 && sci.len() < plain.len() {
        sci
    } else {
        plain
    }
}

/// `line` with every number written out in more than 17 characters (the most a moderate
/// `f64` needs in Rust's shortest round-trip form) replaced by its scientific form where that
/// is shorter: `1e308` for the 309 digits `Display` prints for `1e308`. Numbers inside words
/// (`m2`, `1e5`) and ordinary ones (`100000`, `0.30000000000000004`) are kept as written.
pub fn compact_numbers(line: &str) -> String {
    let b = line.as_bytes();
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut out = String::with_capacity(line.len());
    let (mut copied, mut i) = (0, 0);
    while i < b.len() {
        if !b[i].is_ascii_digit() || (i > 0 && (word(b[i - 1]) || b[i - 1] == b'.')) {
            i += 1;
            continue;
        }
        let start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        if i + 1 < b.len() && b[i] == b'.' && b[i + 1].is_ascii_digit() {
            i += 1;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
        }
        if i < b.len() && (word(b[i]) || b[i] == b'.') {
            continue;
        }
        // ASCII digits and '.' only, so `start..i` are char boundaries.
        let token = &line[start..i];
        if let Ok(v) = token.parse::<f64>() {
            let sci = format!("{v:e}");
            if token.len() > 17 && sci.len() < token.len() {
                out.push_str(&line[copied..start]);
                out.push_str(&sci);
                copied = i;
            }
        }
    }
    out.push_str(&line[copied..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_format_sensibly() {
        assert_eq!(fixed(-0.0001, 2), "0.00");
        assert_eq!(fixed(31.4444, 2), "31.44");
        assert_eq!(sig(0.012345, 3), "0.0123");
        assert_eq!(sig(123.456, 4), "123.5");
        assert_eq!(sig(1.5e7, 3), "1.50e7");
        assert_eq!(short(3.4000000000000004), "3.4");
        assert_eq!(short(100.0), "100");
        assert_eq!(short(0.1 + 0.2), "0.3");
    }

    #[test]
    fn huge_floats_in_error_lines_are_compact() {
        // Guards issue 9 item 13: an error naming 1e308 printed all 309 digits of it.
        let huge = format!("parameter `V` = {} violates `V > 0`", -1e308);
        assert_eq!(
            compact_numbers(&huge),
            "parameter `V` = -1e308 violates `V > 0`"
        );
        let tiny = format!("setting `dt` = {}: too small", 1e-300);
        assert_eq!(compact_numbers(&tiny), "setting `dt` = 1e-300: too small");
        for kept in [
            "--x C3:0:100000:51 and m2 = 1880.5",
            "0.30000000000000004 and 1e308 as typed, d1r_C, x1234567890123456789012",
            "N from 2 to 100000, got `18446744073709551616`",
            "ünïcode 1.5 → `é`",
        ] {
            assert_eq!(compact_numbers(kept), kept);
        }
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(-1e-300), "-1e-300");
        assert_eq!(
            (num(0.1), num(100000.0), num(-3.5)),
            ("0.1".into(), "100000".into(), "-3.5".into())
        );
    }

    #[test]
    fn tables_align() {
        let mut t = Table::new(&["a", "label"]);
        t.row(vec!["1.5".into(), "yaw".into()]);
        t.row(vec!["-10.25".into(), "roll".into()]);
        assert_eq!(
            t.render(),
            "  a       label\n     1.5  yaw\n  -10.25  roll\n"
        );
    }
}
