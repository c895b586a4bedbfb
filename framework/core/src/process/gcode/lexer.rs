//! One line of G-code as a command and its words: `G1 X10.5 Y-2 F1200 ; comment` →
//! `G1` with `X = 10.5`, `Y = -2`, `F = 1200`.

/// The commands the toolpath reader accepts, for messages.
pub(super) const COMMANDS: &str = "G0, G1 (moves), G2/G3 (arcs in XY by I, J), G4 (dwell), G20/G21 (inch/mm), G90/G91 (absolute/relative XYZ), \
     G92 (set position), M82/M83 (absolute/relative E)";

/// One command: its letter and number (`G`, 1) and its parameter words in order.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Command {
    /// `G` or `M`.
    pub letter: char,
    /// The command number (`1` of `G1`; `G01` is `G1`).
    pub number: u32,
    /// The parameter words, upper-case letter and value, in the order written.
    pub words: Vec<(char, f64)>,
}

impl Command {
    /// `G1`, `M82`, ... for messages.
    pub fn name(&self) -> String {
        format!("{}{}", self.letter, self.number)
    }

    /// The value of word `letter`, if given.
    pub fn get(&self, letter: char) -> Option<f64> {
        self.words.iter().find(|(l, _)| *l == letter).map(|(_, v)| *v)
    }
}

/// The line without its comments: `;` to the end of the line, and `( ... )` within it.
fn strip_comments(line: &str) -> Result<String, String> {
    let code = line.split(';').next().unwrap_or("");
    let mut out = String::with_capacity(code.len());
    let mut depth = 0;
    for c in code.chars() {
        match c {
            '(' if depth == 0 => depth = 1,
            '(' => return Err("nested `(` in a comment".into()),
            ')' if depth == 1 => depth = 0,
            ')' => return Err("`)` without `(`".into()),
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    if depth != 0 {
        return Err("comment `(` not closed on this line".into());
    }
    Ok(out)
}

/// A G-code number: an optional sign and digits with at most one decimal point. (Letters never
/// reach it: a letter starts a new word, so `X1e3` reads as `X1 E3`.)
fn decimal(text: &str) -> Option<f64> {
    let digits = text.strip_prefix(['+', '-']).unwrap_or(text);
    let ok = !digits.is_empty()
        && digits.chars().all(|c| c.is_ascii_digit() || c == '.')
        && digits.chars().filter(|&c| c == '.').count() <= 1
        && digits != ".";
    if ok { text.parse().ok() } else { None }
}

/// Splits `text` into words: a letter followed by its number (spaces between words are optional:
/// `G1X10Y2` is read as `G1 X10 Y2`).
fn words(text: &str) -> Result<Vec<(char, String)>, String> {
    let mut out: Vec<(char, String)> = Vec::new();
    for c in text.chars() {
        if c.is_ascii_alphabetic() {
            out.push((c.to_ascii_uppercase(), String::new()));
        } else if c.is_whitespace() {
            continue;
        } else if let Some(last) = out.last_mut() {
            last.1.push(c);
        } else {
            return Err(format!("`{c}` before the first word; a line is words like `G1 X10.5 F1200`"));
        }
    }
    Ok(out)
}

/// The command of `line` (`None` for a blank or comment-only line). A leading line number `N..`
/// is skipped. The message says what is wrong (the caller adds `file:line:`).
pub(super) fn parse_line(line: &str) -> Result<Option<Command>, String> {
    let code = strip_comments(line)?;
    let mut ws = words(&code)?;
    if ws.first().is_some_and(|(l, _)| *l == 'N') {
        ws.remove(0);
    }
    let Some((letter, num)) = ws.first().cloned() else { return Ok(None) };
    if letter != 'G' && letter != 'M' {
        return Err(format!("`{letter}{num}`: a line starts with a G or M command; allowed are {COMMANDS}"));
    }
    let number = match num.parse::<u32>() {
        Ok(n) => n,
        Err(_) => return Err(format!("`{letter}{num}`: expected a whole command number; allowed are {COMMANDS}")),
    };
    let mut params = Vec::with_capacity(ws.len() - 1);
    for (l, text) in &ws[1..] {
        if *l == 'G' || *l == 'M' {
            return Err(format!("`{l}{text}`: one command per line (after `{letter}{num}`)"));
        }
        let v = decimal(text)
            .ok_or_else(|| format!("`{l}{text}`: `{text}` is not a number (digits with an optional sign and point)"))?;
        if params.iter().any(|(p, _)| p == l) {
            return Err(format!("`{l}` given twice"));
        }
        params.push((*l, v));
    }
    Ok(Some(Command { letter, number, words: params }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_numbers_and_comments() {
        let c = parse_line("N10 g01 X10.5 y-2 F1200 (move) ; to the corner").unwrap().unwrap();
        assert_eq!((c.letter, c.number), ('G', 1));
        assert_eq!(c.words, vec![('X', 10.5), ('Y', -2.0), ('F', 1200.0)]);
        assert_eq!(parse_line("G1X1Y.5").unwrap().unwrap().words, vec![('X', 1.0), ('Y', 0.5)]);
        assert_eq!(parse_line("  ; only a comment").unwrap(), None);
        assert_eq!(parse_line("").unwrap(), None);
        for (bad, says) in [
            ("G1 X+-1", "is not a number"),
            ("G1 Xinf", "is not a number"),
            ("G1 X", "is not a number"),
            ("G1 X1 X2", "given twice"),
            ("G1 X1 G0", "one command per line"),
            ("X10", "starts with a G or M"),
            ("G1.5", "whole command number"),
            ("G1 (open", "not closed"),
        ] {
            let e = parse_line(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }
}
