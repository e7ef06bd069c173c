//! Positions: the front end speaks byte offsets into UTF-8 text, LSP speaks lines and UTF-16
//! code units (the encoding every client supports, so the server never negotiates another).
//! A [`LineIndex`] converts between the two for one version of a document.
//!
//! Lines end at `\n` (a `\r` before it is part of the line, and counts as a column like any
//! other character, which is what clients do too). A position past the end of its line is
//! clamped to the line's end, a position inside a surrogate pair to the character's start.

use crate::diagnostics::Span;
use lsp_types::{Position, Range};

/// The byte offsets where the lines of one text start.
#[derive(Debug, Clone)]
pub struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    /// The line starts of `text`.
    pub fn new(text: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    /// The LSP position of byte `offset` of `text` (clamped to the text and to a character
    /// boundary).
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|s| *s <= offset) - 1;
        let col: usize = text[self.starts[line]..offset]
            .chars()
            .map(char::len_utf16)
            .sum();
        Position::new(line as u32, col as u32)
    }

    /// The byte offset of an LSP position in `text`.
    pub fn offset(&self, text: &str, pos: Position) -> usize {
        let Some(&start) = self.starts.get(pos.line as usize) else {
            return text.len();
        };
        let end = self
            .starts
            .get(pos.line as usize + 1)
            .map_or(text.len(), |e| e - 1);
        let mut units = 0usize;
        for (i, c) in text[start..end].char_indices() {
            if units + c.len_utf16() > pos.character as usize {
                return start + i;
            }
            units += c.len_utf16();
        }
        end
    }

    /// The LSP range of a byte span of `text`.
    pub fn range(&self, text: &str, span: Span) -> Range {
        Range::new(
            self.position(text, span.start),
            self.position(text, span.end),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_utf16_units_after_non_ascii_text() {
        // `é` is 2 bytes and 1 unit, `😀` 4 bytes and 2 units.
        let text = "// é😀\nab é😀x\n";
        let ix = LineIndex::new(text);
        let x = text.rfind('x').unwrap_or(0);
        assert_eq!(ix.position(text, x), Position::new(1, 6));
        assert_eq!(ix.offset(text, Position::new(1, 6)), x);
        // Inside the surrogate pair: the character's start.
        assert_eq!(ix.offset(text, Position::new(1, 5)), x - 4);
        // Past the end of a line: its end.
        assert_eq!(
            ix.offset(text, Position::new(0, 99)),
            text.find('\n').unwrap_or(0)
        );
        assert_eq!(ix.position(text, text.len()), Position::new(2, 0));
        assert_eq!(ix.offset(text, Position::new(9, 0)), text.len());
    }
}
