//! A stable text dump of a lowered [`Program`], for snapshot tests and for reading what the
//! front end understood. Numbers print in Rust's shortest round-trip form (`-0` as `0`), rows
//! as `[a1, a2] <= b` in their stored order.

use crate::formula::Ltl;
use crate::model::{Program, SpecBody};
use crate::polytope::{Polytope, SplitPolicy};
use nalgebra::DMatrix;
use std::fmt::Write;

fn num(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v}")
    }
}

fn vec_str(v: impl Iterator<Item = f64>) -> String {
    format!("[{}]", v.map(num).collect::<Vec<_>>().join(", "))
}

fn matrix(m: &DMatrix<f64>) -> String {
    if m.ncols() == 0 {
        return format!("{}×0", m.nrows());
    }
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| vec_str(m.row(i).iter().copied()))
        .collect();
    format!("[{}]", rows.join("; "))
}

fn poly(out: &mut String, indent: &str, p: &Polytope) {
    if p.n_rows() == 0 {
        let _ = writeln!(out, "{indent}(all of R^{})", p.dim());
    }
    for i in 0..p.n_rows() {
        let _ = writeln!(
            out,
            "{indent}{} <= {}",
            vec_str(p.a().row(i).iter().copied()),
            num(p.b()[i])
        );
    }
}

/// Spot-style, fully parenthesised rendering of a formula (the formula's own `Display`).
pub fn ltl_text(f: &Ltl) -> String {
    f.to_string()
}

/// The dump of a whole program.
pub fn dump(p: &Program) -> String {
    let mut out = String::new();
    for s in &p.systems {
        let _ = writeln!(out, "system {}", s.name);
        let _ = writeln!(out, "  state: {}", s.state_vars.join(", "));
        let _ = writeln!(out, "  input: {}", s.input_vars.join(", "));
        let _ = writeln!(out, "  X:");
        poly(&mut out, "    ", &s.x);
        let _ = writeln!(out, "  U:");
        poly(&mut out, "    ", &s.u);
        if let Some(sw) = &s.switch {
            let _ = writeln!(
                out,
                "  discrete input: {} in {{{}}}",
                sw.name,
                sw.values.join(", ")
            );
        }
        if let Some(h) = &s.sample {
            let _ = writeln!(out, "  sample: {} = {}", h.name, num(h.tau));
        }
        if let Some(d) = &s.disturbance {
            let _ = writeln!(out, "  disturbance: {}", d.vars.join(", "));
            let _ = writeln!(out, "  W:");
            poly(&mut out, "    ", &d.w);
        }
        for r in &s.regions {
            let _ = writeln!(out, "  region {} ({} piece(s))", r.name, r.pieces.len());
            for (i, piece) in r.pieces.iter().enumerate() {
                let _ = writeln!(out, "    piece {i}:");
                poly(&mut out, "      ", piece);
            }
        }
        for (i, m) in s.modes.iter().enumerate() {
            let _ = writeln!(out, "  mode {}", m.name);
            if let (Some(v), Some(sw)) = (m.when, &s.switch) {
                let _ = writeln!(out, "    when {} == {}", sw.name, sw.values[v]);
            }
            if let Some(c) = &m.continuous {
                let _ = writeln!(out, "    dx/dt: A = {}", matrix(&c.a));
                let _ = writeln!(out, "    dx/dt: B = {}", matrix(&c.b));
                let _ = writeln!(out, "    dx/dt: f = {}", vec_str(c.f.iter().copied()));
            }
            let _ = writeln!(out, "    A = {}", matrix(&m.map.a));
            let _ = writeln!(out, "    B = {}", matrix(&m.map.b));
            if let Some(e) = s.e(i) {
                let _ = writeln!(out, "    E = {}", matrix(e));
            }
            let _ = writeln!(out, "    f = {}", vec_str(m.map.f.iter().copied()));
            let _ = writeln!(out, "    domain:");
            poly(&mut out, "      ", &m.domain);
        }
        let a = &s.abstraction;
        let split = match a.split {
            SplitPolicy::Bisect => "bisect".to_string(),
            SplitPolicy::Contract { lambda, norm } => {
                format!("contract(lambda = {}, norm = {:?})", num(lambda), norm)
            }
        };
        let _ = writeln!(
            out,
            "  abstraction: order = {:?}, precision = {:?}, split = {split}, max_states = {:?}, max_transitions = {:?}",
            a.order, a.precision, a.max_states, a.max_transitions
        );
        if a.refine {
            let _ = writeln!(
                out,
                "  refine: target_coverage = {:?}, max_seconds = {:?}, refine_with = {:?}{}",
                a.target_coverage,
                a.max_seconds,
                a.refine_with,
                // Only when given, so that the dumps of the files without it stay as they were.
                a.refine_max_states
                    .map_or(String::new(), |n| format!(", refine_max_states = {n}"))
            );
        }
        let _ = writeln!(
            out,
            "  controller: semantics = {:?}, inputs_grid = {:?}",
            s.controller.semantics, s.controller.inputs_grid
        );
    }
    for sp in &p.specs {
        match &sp.body {
            SpecBody::Ltl(f) => {
                let _ = writeln!(out, "spec {} for {}: {}", sp.name, sp.system, ltl_text(f));
            }
            SpecBody::Runs(runs) => {
                let _ = writeln!(out, "spec {} for {}: runs", sp.name, sp.system);
                for r in runs {
                    let _ = writeln!(out, "  {}", r.join(" -> "));
                }
            }
        }
    }
    out
}
