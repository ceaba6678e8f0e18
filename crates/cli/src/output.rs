//! Output helpers shared by the subcommands: JSON lines on stdout, input errors that exit with
//! status 2, stops on request that exit with 75, and a caret line under the offending part of what the user typed.

use std::fmt;
use std::io::{self, Write};
use std::ops::Range;

use serde::Serialize;

/// The exit status for input the user can fix (a formula that does not parse, a malformed
/// trace, an automaton over its size limit), the same status clap uses for usage errors.
pub const EXIT_BAD_INPUT: u8 = 2;

/// The exit status for every other failure (for example a write to stdout that failed).
pub const EXIT_FAILURE: u8 = 1;

/// An error in what the user typed: `main` prints it as `error: …` and exits with
/// [`EXIT_BAD_INPUT`]. The message may span several lines (e.g. a caret line).
#[derive(Debug)]
pub struct BadInput(pub String);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// The exit status of a command that stopped on request (SIGTERM, or a first Ctrl-C) where it
/// can go on from: `siams train --resume` (or the same `siams sweep` again) continues it.
/// EX_TEMPFAIL of sysexits.h ("try again later"); a Slurm array task requeues itself on it.
pub const EXIT_INTERRUPTED: u8 = 75;

/// A command stopped on request, its work saved: `main` prints the message and exits with
/// [`EXIT_INTERRUPTED`].
#[derive(Debug)]
pub struct Interrupted(pub String);

impl fmt::Display for Interrupted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

/// Wraps `message` as a [`BadInput`] error.
pub fn bad_input(message: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(BadInput(message.into()))
}

/// Writes `value` as one line of compact JSON.
pub fn write_json_line(out: &mut dyn Write, value: &impl Serialize) -> anyhow::Result<()> {
    serde_json::to_writer(&mut *out, value)?;
    out.write_all(b"\n")?;
    Ok(())
}

/// Whether `err` is a write to a reader that went away (`siams … | head`), directly or
/// through the JSON writer, which keeps the I/O error inside its own.
pub fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.downcast_ref::<io::Error>()
            .is_some_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
            || e.downcast_ref::<serde_json::Error>()
                .is_some_and(|e| e.io_error_kind() == Some(io::ErrorKind::BrokenPipe))
    })
}

/// Names `message` on stderr (made [`printable`]), ignoring a stderr that is closed.
pub fn warn(message: &str) {
    let _ = writeln!(io::stderr(), "{}", printable(message));
}

/// `message` with every control character but the line break escaped (`\u{1b}`), so that
/// what a user typed (a formula, a file name) cannot drive the terminal when it is echoed.
pub fn printable(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    for c in message.chars() {
        if c.is_control() && c != '\n' {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A headline followed by the line of `text` that holds `span`, with carets under the span,
/// in the style of rustc's diagnostics:
///
/// ```text
/// expected a formula after `U`, found the end of the input
///   |
/// 1 | F (a U
///   |       ^
/// ```
///
/// `span` is a byte range; it is clamped to `text` and to character boundaries, and an empty
/// span gets one caret. Only the line where the span starts is shown (carets stop at its end).
pub fn with_caret(headline: &str, text: &str, span: Range<usize>) -> String {
    let floor = |mut i: usize| {
        i = i.min(text.len());
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let start = floor(span.start);
    let end = floor(span.end.max(span.start));
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line_number = text[..line_start].matches('\n').count() + 1;
    // One display column per character; tabs and other control characters become spaces so the
    // carets stay aligned with what the terminal shows.
    let shown: String = text[line_start..line_end]
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let column = text[line_start..start].chars().count();
    let width = text[start..end.min(line_end)].chars().count().max(1);
    let gutter = " ".repeat(line_number.to_string().len());
    format!(
        "{headline}\n{gutter} |\n{line_number} | {}\n{gutter} | {}{}",
        shown.trim_end(),
        " ".repeat(column),
        "^".repeat(width)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_line_breaks_kept() {
        assert_eq!(
            printable("bad `\u{1b}[31mred`\n\tnext"),
            "bad `\\u{1b}[31mred`\n\\tnext"
        );
    }

    #[test]
    fn caret_at_the_end_of_the_input() {
        assert_eq!(
            with_caret("oops", "F (a U", 6..6),
            "oops\n  |\n1 | F (a U\n  |       ^"
        );
    }

    #[test]
    fn caret_spans_characters_not_bytes() {
        assert_eq!(
            with_caret("oops", "é & ?x", 5..7),
            "oops\n  |\n1 | é & ?x\n  |     ^^"
        );
    }

    #[test]
    fn caret_on_a_later_line() {
        let text = "a &\n\tb ?";
        assert_eq!(
            with_caret("oops", text, 7..8),
            "oops\n  |\n2 |  b ?\n  |    ^"
        );
    }

    #[test]
    fn caret_span_out_of_range_is_clamped() {
        assert_eq!(with_caret("oops", "ab", 5..9), "oops\n  |\n1 | ab\n  |   ^");
    }
}
