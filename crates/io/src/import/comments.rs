//! The comments CellSim3D's `inp.json` may hold, which JSON has not.

/// Removes `//` and `/* */` comments outside strings, keeping line breaks (so that positions in
/// error messages stay right). An unterminated block comment is an error.
pub fn strip_comments(text: &str) -> Result<String, (usize, usize, String)> {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    let (mut line, mut col) = (1usize, 1usize);
    let mut in_string = false;
    while let Some(c) = chars.next() {
        if in_string {
            out.push(c);
            if c == '\\' {
                if let Some(n) = chars.next() {
                    out.push(n);
                    col += 1;
                }
            } else if c == '"' {
                in_string = false;
            }
        } else if c == '"' {
            in_string = true;
            out.push(c);
        } else if c == '/' && chars.peek() == Some(&'/') {
            for n in chars.by_ref() {
                if n == '\n' {
                    out.push('\n');
                    line += 1;
                    col = 0;
                    break;
                }
            }
        } else if c == '/' && chars.peek() == Some(&'*') {
            let (sl, sc) = (line, col);
            chars.next();
            let mut prev = ' ';
            let mut closed = false;
            for n in chars.by_ref() {
                if n == '\n' {
                    out.push('\n');
                    line += 1;
                    col = 0;
                } else {
                    out.push(' ');
                }
                col += 1;
                if prev == '*' && n == '/' {
                    closed = true;
                    break;
                }
                prev = n;
            }
            if !closed {
                return Err((sl, sc, "unterminated /* comment".into()));
            }
            out.push_str("  ");
            continue;
        } else {
            out.push(c);
        }
        if c == '\n' {
            line += 1;
            col = 1;
        } else {
            col += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::strip_comments;

    #[test]
    fn comments_go_and_strings_and_line_breaks_stay() {
        let text = "{\"a\": 1, // one\n \"b\": \"x // y /* z */\", /* two\n lines */ \"c\": 3}";
        let clean = strip_comments(text).unwrap();
        assert_eq!(clean.lines().count(), text.lines().count());
        let v: serde_json::Value = serde_json::from_str(&clean).unwrap();
        assert_eq!(v["b"], "x // y /* z */");
        assert_eq!(v["c"], 3);
        // What follows a comment stays on its line.
        let line_of = |t: &str| t.lines().position(|l| l.contains("\"c\""));
        assert_eq!(line_of(&clean), line_of(text));
        assert_eq!(line_of(text), Some(2));
    }

    #[test]
    fn an_unterminated_block_comment_is_named_where_it_starts() {
        assert_eq!(
            strip_comments("{\n  /* open").unwrap_err(),
            (2, 3, "unterminated /* comment".to_string())
        );
    }
}
