//! Deriving the road train (`models/road_train.ctc`, one indexed template) at N = 1, 2, 4, 8,
//! 16 trailers: `families/derive/N` is parse, family expansion, lowering and derivation
//! (`codegen::derive_source_with`: A, B, V, the hitch forces eliminated symbolically, the
//! residual Jacobians ∂R/∂x, ∂R/∂u) and `families/expand/N` the whole `codegen::expand` with
//! emission (the `model!` macro's work). Targets (issue 11): N = 8 under 50 ms, N = 16 under
//! 0.5 s.
//!
//! Run: `cargo bench -p codegen --bench families -- --warm-up-time 1 --measurement-time 3`.

use codegen::generate::{file_resolver, read_tokens, workspace_root};
use codegen::{EmitOptions, Expansion};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use proc_macro2::{Ident, Literal, Punct, Spacing, Span, TokenStream, TokenTree};
use std::hint::black_box;

/// `include "road_train.ctc" with N = n;` as tokens (the macro path of an instance).
fn instance(n: usize) -> TokenStream {
    [
        TokenTree::Ident(Ident::new("include", Span::call_site())),
        TokenTree::Literal(Literal::string("road_train.ctc")),
        TokenTree::Ident(Ident::new("with", Span::call_site())),
        TokenTree::Ident(Ident::new("N", Span::call_site())),
        TokenTree::Punct(Punct::new('=', Spacing::Alone)),
        TokenTree::Literal(Literal::usize_unsuffixed(n)),
        TokenTree::Punct(Punct::new(';', Spacing::Alone)),
    ]
    .into_iter()
    .collect()
}

fn bench_families(c: &mut Criterion) {
    let path = workspace_root().join("models/road_train.ctc");
    let tokens = read_tokens(&path).unwrap_or_else(|e| panic!("{e}"));
    let dir = path.parent().expect("models/").to_path_buf();
    let mut group = c.benchmark_group("families");
    for n in [1usize, 2, 4, 8, 16] {
        group.bench_with_input(BenchmarkId::new("derive", n), &n, |b, &n| {
            b.iter(|| {
                let mut resolve = file_resolver(dir.clone());
                let consts = [("N".to_string(), n as f64)];
                let sys = codegen::derive_source_with(tokens.clone(), &mut resolve, &consts)
                    .unwrap_or_else(|d| panic!("{d}"));
                assert_eq!(sys.lowered.states.len(), 2 * n + 2);
                black_box(sys)
            })
        });
        let opts = EmitOptions::default();
        let inst = instance(n);
        group.bench_with_input(BenchmarkId::new("expand", n), &n, |b, _| {
            b.iter(|| {
                let mut resolve = file_resolver(dir.clone());
                match codegen::expand(inst.clone(), &mut resolve, &opts) {
                    Expansion::Ok(t) => black_box(t),
                    Expansion::Err(d, _) => panic!("{d}"),
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_families);
criterion_main!(benches);
