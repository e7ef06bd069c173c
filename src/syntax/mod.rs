//! The `.pwa` surface syntax: the pest grammar (`grammar/pwa.pest`) and the spanned AST.
