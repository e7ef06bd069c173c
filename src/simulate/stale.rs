//! Is a controller of this model? A controller file embeds the lowered system it was built
//! for (`model`) and its spec's formula (`formula`); an older one only has its abstraction's
//! `system` (docs/formats.md). [`changes_of`] compares them with the model's, written by the
//! same emitter, and says what differs ([`crate::document::changes::system_changes`]: which
//! mode and which of its matrices, which region, which set), or that the formula changed.

use crate::document::changes::system_changes;
use crate::document::SystemDoc;
use crate::emit::abstraction::system_doc;
use crate::emit::controller::spec_formula;
use crate::model::{Spec, System};

/// The differences between the system (and formula, when the file has one) a controller was
/// built for and the model's `sys` and `spec`, one phrase each; empty when they agree.
pub fn changes_of(
    sys: &System,
    file: &SystemDoc,
    formula: Option<&str>,
    spec: &Spec,
) -> Vec<String> {
    let mut out = system_changes(file, &system_doc(sys));
    if let Some(old) = formula {
        let now = spec_formula(&spec.body);
        if now != old {
            out.push(format!(
                "the spec `{}` changed: `{old}` → `{now}`",
                spec.name
            ));
        }
    }
    out
}
