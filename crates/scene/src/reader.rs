//! A cursor over the text of one scene file that hands out words with their
//! line numbers, as Radiance's `fgetword` reads them.
//!
//! Words are separated by white space; a word that starts with a double (or
//! single) quote runs to the matching quote and may contain spaces. Comments
//! (`#` to the end of the line) and commands (`!` to the end of the line,
//! with backslash-newline continuations) are recognised only where a new
//! primitive may start, exactly as Radiance's `readobj` does; inside an
//! argument list `#` is an ordinary character.

use crate::error::{ErrorKind, Location, Result, SceneError};
use std::path::Path;
use std::sync::Arc;

/// What starts at the current position between primitives.
pub(crate) enum Item {
    /// A `!command` line (without the `!`), continuations joined.
    Command(String, usize),
    /// The start of a primitive (nothing consumed yet).
    Primitive,
    /// The end of the input.
    Eof,
}

/// A cursor over a file's text.
pub(crate) struct Reader<'a> {
    text: &'a [u8],
    pos: usize,
    line: usize,
    last_line: usize,
    file: Arc<Path>,
}

impl<'a> Reader<'a> {
    /// A reader over `text`, which came from `file`.
    pub(crate) fn new(text: &'a str, file: Arc<Path>) -> Self {
        Reader {
            text: text.as_bytes(),
            pos: 0,
            line: 1,
            last_line: 1,
            file,
        }
    }

    /// A location in this file at `line`.
    pub(crate) fn loc_at(&self, line: usize) -> Location {
        Location {
            file: self.file.clone(),
            line,
        }
    }

    fn bump(&mut self) -> Option<u8> {
        let c = *self.text.get(self.pos)?;
        self.pos += 1;
        if c == b'\n' {
            self.line += 1;
        }
        Some(c)
    }

    fn skip_space(&mut self) {
        while let Some(&c) = self.text.get(self.pos) {
            if c.is_ascii_whitespace() {
                self.bump();
            } else {
                break;
            }
        }
    }

    /// Skips white space and comments and says what comes next.
    pub(crate) fn next_item(&mut self) -> Item {
        loop {
            self.skip_space();
            match self.text.get(self.pos) {
                None => return Item::Eof,
                Some(b'#') => {
                    while let Some(c) = self.bump() {
                        if c == b'\n' {
                            break;
                        }
                    }
                }
                Some(b'!') => {
                    let line = self.line;
                    self.bump();
                    let mut cmd = Vec::new();
                    while let Some(c) = self.bump() {
                        if c == b'\\' && self.text.get(self.pos) == Some(&b'\n') {
                            self.bump();
                            cmd.push(b' ');
                            continue;
                        }
                        if c == b'\\'
                            && self.text.get(self.pos) == Some(&b'\r')
                            && self.text.get(self.pos + 1) == Some(&b'\n')
                        {
                            self.bump();
                            self.bump();
                            cmd.push(b' ');
                            continue;
                        }
                        if c == b'\n' {
                            break;
                        }
                        cmd.push(c);
                    }
                    return Item::Command(String::from_utf8_lossy(&cmd).into_owned(), line);
                }
                Some(_) => return Item::Primitive,
            }
        }
    }

    /// The next word and its line, or `None` at the end of the input.
    pub(crate) fn word(&mut self) -> Result<Option<(String, usize)>> {
        self.skip_space();
        let Some(&first) = self.text.get(self.pos) else {
            return Ok(None);
        };
        let line = self.line;
        let mut w = Vec::new();
        if first == b'"' || first == b'\'' {
            self.bump();
            loop {
                match self.bump() {
                    None => {
                        return Err(SceneError::at(
                            self.loc_at(line),
                            ErrorKind::UnterminatedString,
                        ))
                    }
                    Some(c) if c == first => break,
                    Some(c) => w.push(c),
                }
            }
        } else {
            while let Some(&c) = self.text.get(self.pos) {
                if c.is_ascii_whitespace() {
                    break;
                }
                w.push(c);
                self.bump();
            }
        }
        self.last_line = line;
        Ok(Some((String::from_utf8_lossy(&w).into_owned(), line)))
    }

    /// The next word; the end of input is an error saying what was expected.
    pub(crate) fn expect_word(&mut self, what: &str) -> Result<(String, usize)> {
        match self.word()? {
            Some(w) => Ok(w),
            None => Err(SceneError::at(
                self.loc_at(self.last_line),
                ErrorKind::UnexpectedEof(format!("expected {what}")),
            )),
        }
    }

    /// The next word as a non-negative count.
    pub(crate) fn expect_count(&mut self, what: &str) -> Result<usize> {
        let (w, line) = self.expect_word(what)?;
        w.parse::<usize>().map_err(|_| {
            SceneError::at(
                self.loc_at(line),
                ErrorKind::NotANumber {
                    expected: "an argument count",
                    found: w,
                },
            )
        })
    }
}

/// Splits a command line into words as a shell would for the simple cases
/// Radiance scenes use: white space separates, quotes group, a backslash
/// escapes the next character, and `|` separates pipeline stages.
pub(crate) fn split_command(line: &str) -> std::result::Result<Vec<Vec<String>>, String> {
    let mut stages = vec![Vec::new()];
    let mut word = String::new();
    let mut in_word = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\'' | '"' => {
                in_word = true;
                loop {
                    match chars.next() {
                        None => return Err("unterminated quote in command".into()),
                        Some(q) if q == c => break,
                        Some('\\') if c == '"' => {
                            if let Some(n) = chars.next() {
                                word.push(n);
                            }
                        }
                        Some(o) => word.push(o),
                    }
                }
            }
            '\\' => {
                in_word = true;
                if let Some(n) = chars.next() {
                    word.push(n);
                }
            }
            '|' => {
                if in_word {
                    stages
                        .last_mut()
                        .expect("one stage")
                        .push(std::mem::take(&mut word));
                    in_word = false;
                }
                stages.push(Vec::new());
            }
            c if c.is_whitespace() => {
                if in_word {
                    stages
                        .last_mut()
                        .expect("one stage")
                        .push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            ';' | '&' | '>' | '<' | '`' | '$' => {
                return Err(format!("shell syntax '{c}' is not supported"));
            }
            c => {
                in_word = true;
                word.push(c);
            }
        }
    }
    if in_word {
        stages.last_mut().expect("one stage").push(word);
    }
    if stages.iter().any(|s| s.is_empty()) {
        return Err("empty pipeline stage".into());
    }
    Ok(stages)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_pipeline_and_quotes() {
        let s = split_command("genbox m b 1 2 3 | xform -t 1 2 3").unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[0], ["genbox", "m", "b", "1", "2", "3"]);
        assert_eq!(s[1], ["xform", "-t", "1", "2", "3"]);
        let s = split_command("xform -n 'a b' x\\ y.rad").unwrap();
        assert_eq!(s[0], ["xform", "-n", "a b", "x y.rad"]);
        assert!(split_command("xform a.rad ; rm -rf x").is_err());
        assert!(split_command("genbox a b 1 1 1 |").is_err());
    }

    #[test]
    fn words_have_lines_and_quotes() {
        let mut r = Reader::new("a\n \"b c\"\n\n d", Arc::from(Path::new("t.rad")));
        assert!(matches!(r.next_item(), Item::Primitive));
        assert_eq!(r.word().unwrap().unwrap(), ("a".into(), 1));
        assert_eq!(r.word().unwrap().unwrap(), ("b c".into(), 2));
        assert_eq!(r.word().unwrap().unwrap(), ("d".into(), 4));
        assert!(r.word().unwrap().is_none());
        let mut r = Reader::new("\"open", Arc::from(Path::new("t.rad")));
        let e = r.word().unwrap_err();
        assert!(matches!(e.kind, ErrorKind::UnterminatedString));
        assert_eq!(e.location.unwrap().line, 1);
    }

    #[test]
    fn commands_join_continuations() {
        let mut r = Reader::new("# c\n!genbox a \\\n b 1 1 1\nx", Arc::from(Path::new("t")));
        match r.next_item() {
            Item::Command(c, line) => {
                assert_eq!(line, 2);
                assert_eq!(c, "genbox a   b 1 1 1");
            }
            _ => panic!("expected a command"),
        }
        assert!(matches!(r.next_item(), Item::Primitive));
        assert_eq!(r.word().unwrap().unwrap().1, 4);
    }
}
