//! Positions as LSP counts them (line, UTF-16 code unit) to and from the
//! byte offsets of the front end's spans.
//!
//! Every conversion clamps: an editor's position past a line's end or the
//! text's end (a stale request after an edit) lands on the nearest valid
//! offset, never a panic or a split character.

use lsp_types::{Position, Range};

/// Where each line of a text starts, in bytes.
pub struct LineIndex<'t> {
    text: &'t str,
    starts: Vec<usize>,
}

impl<'t> LineIndex<'t> {
    pub fn new(text: &'t str) -> LineIndex<'t> {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { text, starts }
    }

    /// The LSP position of a byte offset (clamped to the text, moved back
    /// to a character boundary).
    pub fn position(&self, offset: usize) -> Position {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = match self.starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.starts[line];
        let col: usize = self.text[start..offset].chars().map(char::len_utf16).sum();
        Position::new(line as u32, col as u32)
    }

    pub fn range(&self, start: usize, end: usize) -> Range {
        Range::new(self.position(start), self.position(end.max(start)))
    }

    /// The byte offset of an LSP position: a line past the end is the
    /// text's end, a column past the line's end is the line's end (before
    /// its `\r\n` or `\n`), a column inside a surrogate pair is the
    /// character's start.
    pub fn offset(&self, pos: Position) -> usize {
        let Some(&start) = self.starts.get(pos.line as usize) else {
            return self.text.len();
        };
        let end = self
            .starts
            .get(pos.line as usize + 1)
            .map_or(self.text.len(), |&s| s - 1);
        let line = self.text[start..end].trim_end_matches('\r');
        let mut units = 0usize;
        for (i, c) in line.char_indices() {
            let next = units + c.len_utf16();
            if next > pos.character as usize {
                return start + i;
            }
            units = next;
        }
        start + line.len()
    }

    /// The 0-based line of an LSP line number that names a line of the
    /// text, 1-based as the front end's messages count.
    pub fn line_start(&self, line: usize) -> Option<usize> {
        self.starts.get(line).copied()
    }
}

/// The position of a 1-based line and 1-based column counted in characters
/// (how `FILE:LINE:COL` messages count), in `text`.
pub fn position_of_line_col(text: &str, line: u32, col: u32) -> Position {
    let index = LineIndex::new(text);
    let Some(start) = index.line_start(line.saturating_sub(1) as usize) else {
        return index.position(text.len());
    };
    let rest = &text[start..];
    let line_text = rest.split('\n').next().unwrap_or("");
    let offset = line_text
        .char_indices()
        .nth(col.saturating_sub(1) as usize)
        .map_or(line_text.len(), |(i, _)| i);
    index.position(start + offset)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_columns_and_back() {
        // 'é' is 2 bytes and 1 UTF-16 unit; '𝑥' is 4 bytes and 2 units.
        let text = "ab\nXé𝑥 := 1;\r\nfin";
        let ix = LineIndex::new(text);
        let colon = text.find(':').unwrap();
        assert_eq!(ix.position(colon), Position::new(1, 5));
        assert_eq!(ix.offset(Position::new(1, 5)), colon);
        // inside the surrogate pair: the character's start
        let x = text.find('𝑥').unwrap();
        assert_eq!(ix.offset(Position::new(1, 3)), x);
        // past the line's end: before its \r\n
        assert_eq!(ix.offset(Position::new(1, 99)), text.find('\r').unwrap());
        assert_eq!(ix.offset(Position::new(9, 0)), text.len());
        // an offset inside a character moves back to its start
        assert_eq!(ix.position(x + 1), ix.position(x));
        assert_eq!(position_of_line_col(text, 2, 3), Position::new(1, 2));
    }
}
