//! Where a process script defines `path` or `rate`, for messages about values returned at run
//! time (rhai reports positions of its own errors, not of values Rust finds wrong).

/// A position in the source, 1-based line and column.
struct Cursor {
    chars: Vec<char>,
    i: usize,
    line: usize,
    column: usize,
}

impl Cursor {
    fn peek(&self, ahead: usize) -> Option<char> {
        self.chars.get(self.i + ahead).copied()
    }

    fn bump(&mut self) {
        if self.peek(0) == Some('\n') {
            self.line += 1;
            self.column = 1;
        } else {
            self.column += 1;
        }
        self.i += 1;
    }

    /// Past the end of the line (`// ...`).
    fn skip_line_comment(&mut self) {
        while self.peek(0).is_some_and(|c| c != '\n') {
            self.bump();
        }
    }

    /// Past the matching `*/` (block comments nest).
    fn skip_block_comment(&mut self) {
        let mut nesting = 0usize;
        while let Some(c) = self.peek(0) {
            match (c, self.peek(1)) {
                ('/', Some('*')) => {
                    nesting += 1;
                    self.bump();
                }
                ('*', Some('/')) => {
                    nesting -= 1;
                    self.bump();
                    if nesting == 0 {
                        self.bump();
                        return;
                    }
                }
                _ => {}
            }
            self.bump();
        }
    }

    /// Past the closing `quote` (backslash escapes, except in back-tick strings).
    fn skip_string(&mut self, quote: char) {
        self.bump();
        while let Some(c) = self.peek(0) {
            self.bump();
            if c == quote {
                return;
            }
            if c == '\\' && quote != '`' {
                self.bump();
            }
        }
    }

    /// The identifier starting here.
    fn word(&mut self) -> String {
        let mut word = String::new();
        while let Some(c) = self.peek(0).filter(|c| c.is_alphanumeric() || *c == '_') {
            word.push(c);
            self.bump();
        }
        word
    }

    /// The next character that is not white space.
    fn next_visible(&self) -> Option<char> {
        self.chars[self.i..].iter().copied().find(|c| !c.is_whitespace())
    }
}

/// `line:column` (1-based) of a top-level definition of `name`: the last `fn name(` or
/// `let name` / `const name` outside every brace, string and comment.
pub(crate) fn definition(source: &str, name: &str) -> Option<(usize, usize)> {
    let mut cursor = Cursor { chars: source.chars().collect(), i: 0, line: 1, column: 1 };
    let mut depth = 0usize;
    let mut keyword: Option<(String, usize, usize)> = None;
    let mut found = None;
    while let Some(c) = cursor.peek(0) {
        match (c, cursor.peek(1)) {
            ('/', Some('/')) => cursor.skip_line_comment(),
            ('/', Some('*')) => cursor.skip_block_comment(),
            ('"' | '`' | '\'', _) => {
                cursor.skip_string(c);
                keyword = None;
            }
            _ if c.is_alphabetic() || c == '_' => {
                let (line, column) = (cursor.line, cursor.column);
                let word = cursor.word();
                let defines = |k: &str| k == "let" || k == "const" || (k == "fn" && cursor.next_visible() == Some('('));
                if let Some((k, l, col)) = &keyword
                    && depth == 0
                    && word == name
                    && defines(k)
                {
                    found = Some((*l, *col));
                }
                keyword = Some((word, line, column));
            }
            _ => {
                match c {
                    '{' => depth += 1,
                    '}' => depth = depth.saturating_sub(1),
                    _ => {}
                }
                if !c.is_whitespace() {
                    keyword = None;
                }
                cursor.bump();
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::definition;

    #[test]
    fn finds_top_level_definitions_only() {
        let source = "// fn path(t)\nlet s = \"\\\" let path\";\nfn helper() { let path = 1; }\n\
                      /* let path */\n  fn path (t) { [t, 0, 0] }\nconst rate = 2;";
        assert_eq!(definition(source, "path"), Some((5, 3)));
        assert_eq!(definition(source, "rate"), Some((6, 1)));
        assert_eq!(definition(source, "other"), None);
    }
}
