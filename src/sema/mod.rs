//! Semantic analysis: name resolution and the checks that need no LP.
