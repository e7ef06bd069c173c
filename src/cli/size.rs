//! The size of `compile`'s outputs, estimated before anything is written: the abstraction's
//! DOT (`<system>.abstraction.dot`) has one line per transition, and with the default formats
//! it can pass hundreds of megabytes (a refined 1-D system of a million transitions). When
//! `--emit` is not given and that estimate passes `--warn-size`, only the JSON files are
//! written (the abstraction's JSON is streamed, never held in memory), with a note that says
//! how to get the rest (docs/formats.md, "Size").

use super::{CompileArgs, EmitFormat};
use crate::abstraction::Abstraction;
use crate::model::System;

/// Bytes of DOT for one transition line beside the two quoted names: `  "a" -> "b";\n`.
const DOT_EDGE_BYTES: usize = 8;
/// Bytes of DOT for one node line beside its quoted name: `  "a";\n`.
const DOT_NODE_BYTES: usize = 4;

/// Bytes of DOT that mark the remainder's node: ` [style=dashed]`.
const DOT_DASHED_BYTES: usize = 15;

/// The size of `<system>.abstraction.dot`, counted from the state names without writing it:
/// its node and edge lines exactly (stable names have no `"` or `\` to escape), without the
/// header and the closing line (under 200 bytes).
pub fn abstraction_dot_bytes(abs: &Abstraction) -> usize {
    let name = |id: usize| abs.state_name(id).len() + 2;
    let states = abs.cells.len() + usize::from(abs.remainder.is_some());
    let dashed = if abs.remainder.is_some() {
        DOT_DASHED_BYTES
    } else {
        0
    };
    let nodes: usize = (0..states)
        .map(|id| name(id) + DOT_NODE_BYTES)
        .sum::<usize>()
        + dashed;
    let edges: usize = abs
        .transitions
        .iter()
        .map(|t| name(t.from) + name(t.to) + DOT_EDGE_BYTES)
        .sum();
    nodes.saturating_add(edges)
}

/// The arguments to write `sys`'s files with: `None` (as given) unless `--emit` was left to
/// its default and the abstraction's DOT would pass `--warn-size` megabytes; then a copy that
/// writes JSON only, after a note on stderr.
pub fn fit(args: &CompileArgs, sys: &System, abs: &Abstraction) -> Option<CompileArgs> {
    // `--check` decides as the run it checks did, so that both hold the same files.
    if !args.emit.is_empty() {
        return None;
    }
    let dot = abstraction_dot_bytes(abs);
    if dot <= args.warn_size.saturating_mul(1_000_000) as usize {
        return None;
    }
    eprintln!(
        "note: `{}.abstraction.dot` alone would take {} ({dot} bytes, {} transitions), more \
         than `--warn-size {}` (MB): writing the JSON files only; `--emit json,dot,svg` writes \
         every format",
        sys.name,
        crate::resources::human_bytes(dot),
        abs.transitions.len(),
        args.warn_size
    );
    let mut narrowed = args.clone();
    narrowed.emit = vec![EmitFormat::Json];
    Some(narrowed)
}
