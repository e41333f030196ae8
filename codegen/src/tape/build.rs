//! The parts of [`RuntimeModel::from_system`](super::RuntimeModel::from_system) that are not
//! one program per emitted function: the register layout of the symbols, the output steps, the
//! compiled `require`s and the (leaked) [`ModelInfo`].

use super::compile::{Compiler, Layout};
use super::program::Reg;
use super::{Check, OutputStep, RequireInfo, leak, leak_slice};
use crate::derive::System;
use crate::lower::Lowered;
use ctc_runtime::{ModelInfo, ParamInfo, StateGroup};
use std::collections::HashMap;

/// Registers of the symbols from 0: parameters, states, inputs, derivatives, then the outputs
/// (unknowns in declaration order, then the named outputs).
pub(super) fn layout(l: &Lowered) -> Layout {
    let mut layout = Layout {
        np: l.params.len(),
        n: l.states.len(),
        nu: l.inputs.len(),
        ny: l.unknowns.len() + l.outputs.len(),
        regs: HashMap::new(),
    };
    let named: Vec<_> = l.outputs.iter().map(|o| o.sym).collect();
    let blocks = [
        (layout.p(), &l.params[..]),
        (layout.x(), &l.states[..]),
        (layout.u(), &l.inputs[..]),
        (layout.xd(), &l.ders[..]),
        (layout.y(), &l.unknowns[..]),
        (layout.y() + l.unknowns.len(), &named[..]),
    ];
    for (at, syms) in blocks {
        for (k, &s) in syms.iter().enumerate() {
            layout.regs.insert(s, (at + k) as Reg);
        }
    }
    layout
}

/// The outputs as the emitted `outputs` computes them: the unknowns in reverse elimination
/// order, then the named outputs in source order (each may read the ones before it).
pub(super) fn output_steps(sys: &System, layout: &Layout) -> Vec<OutputStep> {
    let l = &sys.lowered;
    let g = &l.graph;
    let unknowns = sys.outputs.iter().rev().map(|e| (e.value, e.unknown));
    let named = (l.outputs.iter().enumerate()).map(|(i, o)| (o.value, l.unknowns.len() + i));
    unknowns
        .chain(named)
        .map(|(value, k)| OutputStep {
            prog: Compiler::program(g, layout, &[(0, value)]),
            reg: layout.y() + k,
        })
        .collect()
}

/// The `require` conditions compiled (roots 0 and 1: the two sides), and their texts.
pub(super) fn checks(l: &Lowered, layout: &Layout) -> (Vec<Check>, Vec<RequireInfo>) {
    let g = &l.graph;
    let mut requires = Vec::new();
    let checks = l
        .requires
        .iter()
        .map(|r| {
            let info = RequireInfo {
                param: leak(l.def.params[r.param].name.to_string()),
                condition: leak(r.text.clone()),
                reason: leak(r.reason.clone()),
            };
            requires.push(info);
            Check {
                prog: Compiler::program(g, layout, &[(0, r.lhs), (1, r.rhs)]),
                op: r.op,
                param: r.param,
                info,
            }
        })
        .collect();
    (checks, requires)
}

/// The model's names and metadata, leaked once (see the [module docs](super)).
pub(super) fn model_info(l: &Lowered) -> &'static ModelInfo {
    let def = &l.def;
    let names = |ds: &[crate::ast::Decl]| -> Vec<&'static str> {
        ds.iter().map(|d| leak(d.name.to_string())).collect()
    };
    let states = leak_slice(names(&def.states));
    let groups: Vec<StateGroup> = l
        .groups
        .iter()
        .map(|(gname, idx)| StateGroup {
            name: leak(gname.clone()),
            states: leak_slice(idx.iter().map(|&i| states[i]).collect()),
        })
        .collect();
    let params: Vec<ParamInfo> = def
        .params
        .iter()
        .map(|d| ParamInfo {
            name: leak(d.name.to_string()),
            doc: leak(d.doc.clone()),
        })
        .collect();
    let speed = l.speed.map(|i| params[i].name);
    let doc = def
        .doc
        .iter()
        .map(|l| format!(" {l}"))
        .collect::<Vec<_>>()
        .join("\n");
    let mut outputs = names(&def.unknowns);
    outputs.extend(l.outputs.iter().map(|o| leak(o.name.clone())));
    Box::leak(Box::new(ModelInfo {
        name: leak(def.name.to_string()),
        doc: leak(doc),
        states,
        inputs: leak_slice(names(&def.inputs)),
        params: leak_slice(params),
        outputs: leak_slice(outputs),
        speed,
        groups: leak_slice(groups),
    }))
}
