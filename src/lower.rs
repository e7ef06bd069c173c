//! Lowering of the checked AST to the core [`crate::model`], with the geometric checks.
