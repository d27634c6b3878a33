//! User-facing scene errors: `file:line:col`, the offending line with a caret
//! under the offending text, and what was expected (in the style of rustc and
//! Tungsten's scene loader). Every error a user can cause ends up here; the
//! CLI prints it and exits with code 2.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A scene error located in a source file.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// The file the error is in (as given by the user, not canonicalised).
    pub path: PathBuf,
    /// 1-based line, 0 when the error has no location (e.g. an unreadable file).
    pub line: usize,
    /// 1-based column in characters.
    pub col: usize,
    /// What went wrong, one line.
    pub message: String,
    /// The source line holding the error (empty when there is none).
    pub source_line: String,
    /// Caret columns, 0-based character offsets in `source_line`.
    pub caret: Range<usize>,
    /// What was expected instead, if there is something useful to say.
    pub expected: Option<String>,
}

impl SceneError {
    /// An error without a source location (the file itself is the problem).
    pub fn file(path: &Path, message: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            line: 0,
            col: 0,
            message: message.into(),
            source_line: String::new(),
            caret: 0..0,
            expected: None,
        }
    }

    /// An error at byte range `span` of `source`.
    pub fn at(path: &Path, source: &str, span: Range<usize>, message: impl Into<String>) -> Self {
        let start = floor_char_boundary(source, span.start.min(source.len()));
        let end = floor_char_boundary(source, span.end.clamp(start, source.len()));
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..].find('\n').map_or(source.len(), |i| start + i);
        let line = source[..start].matches('\n').count() + 1;
        let source_line = source[line_start..line_end].trim_end_matches('\r').to_string();
        let col0 = source[line_start..start].chars().count();
        let caret_end = col0 + source[start..end.min(line_end).max(start)].chars().count();
        Self {
            path: path.to_path_buf(),
            line,
            col: col0 + 1,
            message: message.into(),
            source_line,
            caret: col0..caret_end.max(col0 + 1),
            expected: None,
        }
    }

    /// Adds what was expected.
    pub fn expected(mut self, what: impl Into<String>) -> Self {
        self.expected = Some(what.into());
        self
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "error: {}", self.message)?;
        if self.line == 0 {
            write!(f, "  --> {}", self.path.display())?;
            if let Some(e) = &self.expected {
                write!(f, "\n   = expected {e}")?;
            }
            return Ok(());
        }
        let num = self.line.to_string();
        let pad = " ".repeat(num.len());
        writeln!(f, "{pad}--> {}:{}:{}", self.path.display(), self.line, self.col)?;
        writeln!(f, "{pad} |")?;
        writeln!(f, "{num} | {}", self.source_line)?;
        let carets = "^".repeat(self.caret.len().max(1));
        write!(f, "{pad} | {}{carets}", " ".repeat(self.caret.start))?;
        if let Some(e) = &self.expected {
            write!(f, " expected {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}
