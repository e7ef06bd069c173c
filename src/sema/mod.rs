//! Semantic analysis: name resolution and the checks that need no LP.

/// The closest candidate to `name` by edit distance, if it is close enough to be a plausible
/// typo (at most a third of the name's length, and at least one edit).
pub fn suggest<'a>(name: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .iter()
        .filter(|c| **c != name)
        .map(|c| (strsim::levenshtein(name, c), *c))
        .filter(|(d, _)| *d <= limit)
        .min()
        .map(|(_, c)| c)
}
