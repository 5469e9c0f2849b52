//! Positions in a text: [`Pos`] (line and column) and [`LineIndex`], which finds the position
//! of a byte offset in time independent of the line's length. The lowest layer of the crate:
//! it imports nothing of it, and errors ([`crate::error`]), the URDF parser and the xacro
//! reader all import it.

use std::fmt;

/// A position in the URDF text: 1-based line and column (columns count characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, serde::Serialize)]
pub struct Pos {
    /// Line, from 1.
    pub line: u32,
    /// Column, from 1.
    pub column: u32,
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// Byte offset to line and column, built once per document (roxmltree's own `text_pos_at`
/// rescans from the start, which is quadratic over a whole file).
pub(crate) struct LineIndex<'a> {
    text: &'a str,
    starts: Vec<usize>,
    /// For text that is not all ASCII: the number of characters before byte `STRIDE * k`, for
    /// every `k`, so that a column costs at most `STRIDE` bytes of counting (it used to count
    /// from the line's start: quadratic in the length of a line, 45 s for a 7.3 MB one-line
    /// URDF). `None` for ASCII text, where a column is a byte offset.
    chars_at: Option<Vec<usize>>,
    /// Bytes counted by [`LineIndex::pos`] so far (the work-counting test).
    #[cfg(test)]
    pub(crate) counted: std::cell::Cell<usize>,
}

/// Bytes between two checkpoints of [`LineIndex`]'s character counts.
const STRIDE: usize = 64;

/// Characters in a run of UTF-8 bytes: the bytes that do not continue a character.
fn char_starts(b: &[u8]) -> usize {
    b.iter().filter(|&&c| (c & 0xC0) != 0x80).count()
}

impl<'a> LineIndex<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        let mut starts = vec![0];
        starts.extend(
            text.bytes()
                .enumerate()
                .filter(|(_, b)| *b == b'\n')
                .map(|(i, _)| i + 1),
        );
        let chars_at = (!text.is_ascii()).then(|| {
            // One count per checkpoint 0, STRIDE, 2 STRIDE, .. up to and past the end.
            let mut at = Vec::with_capacity(text.len() / STRIDE + 2);
            let mut n = 0;
            at.push(0);
            for c in text.as_bytes().chunks(STRIDE) {
                n += char_starts(c);
                at.push(n);
            }
            at
        });
        LineIndex {
            text,
            starts,
            chars_at,
            #[cfg(test)]
            counted: std::cell::Cell::new(0),
        }
    }

    /// Characters before byte `byte` (at most `STRIDE` bytes counted).
    fn chars_before(&self, byte: usize) -> usize {
        match &self.chars_at {
            None => byte,
            Some(at) => {
                let k = byte / STRIDE;
                let run = &self.text.as_bytes()[k * STRIDE..byte];
                #[cfg(test)]
                self.counted.set(self.counted.get() + run.len());
                at[k] + char_starts(run)
            }
        }
    }

    /// The line and column (both from 1, the column in characters) of byte `byte`: a binary
    /// search for the line and at most `2 * STRIDE` bytes counted, whatever the line's length.
    pub(crate) fn pos(&self, byte: usize) -> Pos {
        let byte = byte.min(self.text.len());
        let line = self.starts.partition_point(|&s| s <= byte) - 1;
        let start = self.starts[line];
        let column = self.chars_before(byte) - self.chars_before(start);
        Pos {
            line: line as u32 + 1,
            column: column as u32 + 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_index_matches_a_hand_count() {
        let t = "ab\ncdé\n\nx";
        let li = LineIndex::new(t);
        assert_eq!(li.pos(0), Pos { line: 1, column: 1 });
        assert_eq!(li.pos(3), Pos { line: 2, column: 1 });
        // 'x' is after "ab\n" (3) + "cdé\n" (5 bytes) + "\n" (1) = byte 9, line 4.
        assert_eq!(li.pos(9), Pos { line: 4, column: 1 });
        // The newline after é is byte 7, column 4 (c, d, é counted as one character each).
        assert_eq!(li.pos(7), Pos { line: 2, column: 4 });
    }

    /// A column costs a bounded count, whatever the line's length: 30,000 positions on one
    /// 1.6 MB line of mixed ASCII and two-byte characters count at most 2 * STRIDE bytes each
    /// (counting from the line's start, as before, would count 24 GB), and every column equals
    /// a count of the characters from the line's start made here independently.
    #[test]
    fn line_index_columns_cost_a_bounded_count_on_one_long_line() {
        let unit = "<link name=\"é\"/>"; // 17 bytes, 16 characters
        let text = unit.repeat(100_000);
        let li = LineIndex::new(&text);
        let mut queries = 0;
        for k in (0..100_000).step_by(3) {
            let byte = k * unit.len();
            let p = li.pos(byte);
            assert_eq!(p.line, 1);
            if k % 999 == 0 {
                assert_eq!(p.column as usize, text[..byte].chars().count() + 1);
            }
            queries += 1;
        }
        assert!(
            li.counted.get() <= queries * 2 * STRIDE,
            "{}",
            li.counted.get()
        );
        // ASCII text counts nothing at all.
        let ascii = "<a/>".repeat(100_000);
        let li = LineIndex::new(&ascii);
        assert_eq!(li.pos(ascii.len()).column as usize, ascii.len() + 1);
        assert_eq!(li.counted.get(), 0);
    }
}
