//! The C names of a model's parameters: the DSL name unless C, C++, `<math.h>`, a compiler or
//! the header itself reserves it ([`c_field_names`]).

use crate::derive::System;
use crate::emit::snake_case;

/// C89–C23 keywords (those without a leading underscore) and C++ keywords, including the
/// alternative operator spellings, none of which can name a struct field.
const C_KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "alignas",
    "alignof",
    "bool",
    "constexpr",
    "false",
    "nullptr",
    "static_assert",
    "thread_local",
    "true",
    "typeof",
    "typeof_unqual",
    "and",
    "and_eq",
    "asm",
    "bitand",
    "bitor",
    "catch",
    "char8_t",
    "char16_t",
    "char32_t",
    "class",
    "compl",
    "concept",
    "consteval",
    "constinit",
    "const_cast",
    "co_await",
    "co_return",
    "co_yield",
    "decltype",
    "delete",
    "dynamic_cast",
    "explicit",
    "export",
    "friend",
    "mutable",
    "namespace",
    "new",
    "noexcept",
    "not",
    "not_eq",
    "operator",
    "or",
    "or_eq",
    "private",
    "protected",
    "public",
    "reinterpret_cast",
    "requires",
    "static_cast",
    "template",
    "this",
    "throw",
    "try",
    "typeid",
    "typename",
    "using",
    "virtual",
    "wchar_t",
    "xor",
    "xor_eq",
];

/// Object-like macros of `<math.h>` (C99, C23 and the POSIX/GNU extensions) and the
/// predefined macros of GNU C modes, which would be expanded in a field declaration.
const C_MACROS: &[&str] = &[
    "NAN",
    "INFINITY",
    "HUGE_VAL",
    "HUGE_VALF",
    "HUGE_VALL",
    "SNAN",
    "SNANF",
    "SNANL",
    "MAXFLOAT",
    "MATH_ERRNO",
    "MATH_ERREXCEPT",
    "math_errhandling",
    "FP_INFINITE",
    "FP_NAN",
    "FP_NORMAL",
    "FP_SUBNORMAL",
    "FP_ZERO",
    "FP_FAST_FMA",
    "FP_FAST_FMAF",
    "FP_FAST_FMAL",
    "FP_ILOGB0",
    "FP_ILOGBNAN",
    "FP_LLOGB0",
    "FP_LLOGBNAN",
    "FP_INT_UPWARD",
    "FP_INT_DOWNWARD",
    "FP_INT_TOWARDZERO",
    "FP_INT_TONEARESTFROMZERO",
    "FP_INT_TONEAREST",
    "linux",
    "unix",
    "i386",
];

/// The `M_` constants of POSIX `<math.h>`; glibc adds each with the suffixes of
/// [`FLOAT_SUFFIXES`] (`M_PIl`, `M_PIf128`), as it does for `HUGE_VAL_` and `SNAN`.
const M_CONSTANTS: &[&str] = &[
    "M_E",
    "M_LOG2E",
    "M_LOG10E",
    "M_LN2",
    "M_LN10",
    "M_PI",
    "M_PI_2",
    "M_PI_4",
    "M_1_PI",
    "M_2_PI",
    "M_2_SQRTPI",
    "M_SQRT2",
    "M_SQRT1_2",
];

/// Type suffixes of glibc's constants.
const FLOAT_SUFFIXES: &[&str] = &["", "f", "l", "f32", "f64", "f128", "f32x", "f64x"];

/// Whether `name` is one of the `<math.h>` constants with a type suffix.
fn is_math_constant(name: &str) -> bool {
    let upper: Vec<String> = FLOAT_SUFFIXES.iter().map(|s| s.to_uppercase()).collect();
    M_CONSTANTS.iter().any(|c| {
        name.strip_prefix(c)
            .is_some_and(|rest| FLOAT_SUFFIXES.contains(&rest))
    }) || name
        .strip_prefix("HUGE_VAL_")
        .is_some_and(|rest| upper.iter().any(|u| u == rest))
        || name
            .strip_prefix("SNAN")
            .is_some_and(|rest| upper.iter().any(|u| u == rest))
}

/// The macros the header defines after the model's upper-case prefix (`ESTM_N`, …).
const OWN_MACROS: &[&str] = &["H", "N", "NU", "NY", "NP", "NREQ", "HAS_DEFAULTS"];

/// Whether `name` cannot be a field of the parameter struct of a model whose macros begin with
/// `macro_prefix` (`ESTM_`).
fn is_reserved_field(name: &str, macro_prefix: &str) -> bool {
    C_KEYWORDS.contains(&name)
        || C_MACROS.contains(&name)
        || is_math_constant(name)
        || name
            .strip_prefix(macro_prefix)
            .is_some_and(|rest| OWN_MACROS.contains(&rest))
}

/// The C field of each parameter, in declaration order: the DSL name, or for a name C cannot
/// take as a field (see the module docs) the name with `_` (then `_2`, `_3`, …) appended, the
/// first that is neither reserved nor another parameter's name or field. (The reserved names
/// are a finite list, so the search ends.)
pub fn c_field_names(sys: &System) -> Vec<String> {
    let def = &sys.lowered.def;
    let macro_prefix = format!("{}_", snake_case(&def.name.to_string()).to_uppercase());
    let dsl: Vec<String> = def.params.iter().map(|d| d.name.to_string()).collect();
    let mut out: Vec<String> = Vec::with_capacity(dsl.len());
    for name in &dsl {
        if !is_reserved_field(name, &macro_prefix) {
            out.push(name.clone());
            continue;
        }
        let free = |c: &String| {
            !is_reserved_field(c, &macro_prefix) && !dsl.contains(c) && !out.contains(c)
        };
        let mut cand = format!("{name}_");
        let mut k = 2;
        while !free(&cand) {
            cand = format!("{name}_{k}");
            k += 1;
        }
        out.push(cand);
    }
    out
}
