//! Parsers: Spot's infix syntax and LTL2Action's prefix form (as JSON arrays).
//!
//! # Spot syntax
//!
//! | operator | spellings | | operator | spellings |
//! |---|---|---|---|---|
//! | not | `!` `~` | | until | `U` |
//! | eventually | `F` `<>` | | release | `R` `V` |
//! | always | `G` `[]` | | weak until | `W` |
//! | next | `X` `()` | | strong release | `M` |
//! | and | `&` `&&` `/\` | | implies | `->` `=>` |
//! | or | `\|` `\|\|` `\/` | | equivalent | `<->` `<=>` |
//! | xor | `xor` `^` | | constants | `true` `1` `false` `0` |
//!
//! Precedence, loosest first, as in Spot: `->` `<->` (right-associative); `|`; `xor`; `&`
//! (left-associative); `U` `R` `W` `M` (right-associative, so `a U b U c` is `a U (b U c)`);
//! then the prefix operators `!` `F` `G` `X`, which bind tighter than every binary operator
//! (`F a U b` is `(F a) U b`).
//!
//! Propositions are identifiers `[A-Za-z_][A-Za-z0-9_]*` other than the keywords (`F`, `G`,
//! `X`, `U`, `R`, `V`, `W`, `M`, `true`, `false`, `xor`, and LTL2Action's `True`/`False`), or
//! any text in double quotes (`"check letter"`, with `\"` and `\\` escapes) other than the
//! [`RESERVED_NAMES`]. Unlike Spot, `GFa` is one proposition named
//! `GFa`: write `G F a` for the formula.
//!
//! # Prefix form
//!
//! LTL2Action's nested tuples written as JSON: a string is a proposition (`"True"`/`"False"`, or
//! JSON `true`/`false`, are the constants), an array is an operator name followed by its
//! operands: `["and", ["eventually", "a"], ["until", ["not", "b"], "c"]]`. Operator names are
//! those of [`Operator::prefix_name`]; `and`/`or` take two or more operands.
//!
//! # Limits
//!
//! No input panics or overflows the stack: operators may nest at most [`MAX_NESTING`] deep
//! (deeper input is a [`ParseErrorKind::TooDeep`] error), and a formula may name at most
//! [`MAX_PROPOSITIONS`](crate::MAX_PROPOSITIONS) distinct propositions.

use std::fmt;
use std::ops::Range;

use crate::formula::{BinaryOp, Formula, NaryOp, Operator, PropositionError, Store, UnaryOp};

pub use crate::formula::RESERVED_NAMES;

/// How deeply operators may nest in a parsed formula.
pub const MAX_NESTING: usize = 128;

/// How deeply the text may nest (parentheses and operator operands together). Twice
/// [`MAX_NESTING`], since printing a formula of depth d nests its text at most 2·d deep
/// (`F(…)`, `x xor (…)`), so every formula the parser accepts also reads back from its text.
const MAX_SYNTAX_NESTING: usize = 2 * MAX_NESTING;

/// A parse error: where it is (a byte span of the input) and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    /// The offending bytes of the input (empty at the end of input).
    pub span: Range<usize>,
    /// What is wrong.
    pub kind: ParseErrorKind,
}

/// What a [`ParseError`] is about.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ParseErrorKind {
    /// The input holds no formula at all.
    Empty,
    /// A formula was expected after an operator (or at the start), but something else came.
    ExpectedFormula {
        /// The operator the formula should follow, if any.
        after: Option<String>,
        /// What came instead (`None` at the end of input).
        found: Option<String>,
    },
    /// A `(` without its `)`.
    UnclosedParen {
        /// What came where `)` was expected (`None` at the end of input).
        found: Option<String>,
    },
    /// A complete formula is followed by something that cannot continue it.
    Unexpected {
        /// The token that came.
        found: String,
    },
    /// A character that no token starts with.
    UnknownCharacter(char),
    /// A double-quoted proposition without its closing quote.
    UnterminatedQuote,
    /// `""`: a proposition needs a name.
    EmptyProposition,
    /// A quoted proposition named like a constant (`"true"`, `"True"`, …), which the prefix
    /// form could not tell from the constant.
    ReservedName(String),
    /// The byte input is not valid UTF-8.
    InvalidUtf8,
    /// Operators nest deeper than [`MAX_NESTING`].
    TooDeep,
    /// Parentheses and operands nest deeper in the text than the parser follows (twice
    /// [`MAX_NESTING`]), whatever the formula's own depth.
    TextTooDeep,
    /// More distinct propositions than a store can hold.
    TooManyPropositions,
    /// A malformed prefix-form (JSON) formula; the message says how.
    Prefix(String),
}

impl fmt::Display for ParseErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParseErrorKind::Empty => write!(f, "expected a formula, found nothing"),
            ParseErrorKind::ExpectedFormula { after, found } => {
                write!(f, "expected a formula")?;
                if let Some(op) = after {
                    write!(f, " after `{op}`")?;
                }
                match found {
                    Some(tok) => write!(f, ", found `{tok}`"),
                    None => write!(f, ", found the end of the input"),
                }
            }
            ParseErrorKind::UnclosedParen { found } => match found {
                Some(tok) => write!(f, "expected `)` to close this `(`, found `{tok}`"),
                None => write!(f, "this `(` is never closed: expected `)`"),
            },
            ParseErrorKind::Unexpected { found } => write!(
                f,
                "unexpected `{found}`: expected a binary operator or the end of the formula"
            ),
            ParseErrorKind::UnknownCharacter(c) => write!(f, "unexpected character `{c}`"),
            ParseErrorKind::UnterminatedQuote => {
                write!(f, "this quoted proposition is never closed: expected `\"`")
            }
            ParseErrorKind::EmptyProposition => write!(f, "a quoted proposition needs a name"),
            ParseErrorKind::ReservedName(name) => {
                write!(f, "`{name}` is a constant, so it cannot name a proposition")
            }
            ParseErrorKind::InvalidUtf8 => write!(f, "the input is not valid UTF-8"),
            ParseErrorKind::TooDeep => write!(
                f,
                "operators nest more than {MAX_NESTING} levels deep; split the formula up"
            ),
            ParseErrorKind::TextTooDeep => write!(
                f,
                "parentheses and operands nest more than {MAX_SYNTAX_NESTING} levels deep in \
                 the text; remove redundant parentheses or split the formula up"
            ),
            ParseErrorKind::TooManyPropositions => write!(
                f,
                "too many distinct propositions (at most {})",
                crate::MAX_PROPOSITIONS
            ),
            ParseErrorKind::Prefix(message) => f.write_str(message),
        }
    }
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at {}..{}", self.kind, self.span.start, self.span.end)
    }
}

impl std::error::Error for ParseError {}

impl From<PropositionError> for ParseErrorKind {
    fn from(e: PropositionError) -> Self {
        match e {
            PropositionError::TooMany => ParseErrorKind::TooManyPropositions,
            PropositionError::Empty => ParseErrorKind::EmptyProposition,
            PropositionError::Reserved(name) => ParseErrorKind::ReservedName(name),
        }
    }
}

impl ParseError {
    fn new(span: Range<usize>, kind: ParseErrorKind) -> Self {
        ParseError { span, kind }
    }
}

impl Store {
    /// Parses `text` in Spot's syntax into a canonical formula.
    ///
    /// ```
    /// let mut store = siams_ltl::Store::new();
    /// let f = store.parse("a U b U c").unwrap();
    /// assert_eq!(store.display(f).to_string(), "a U (b U c)");
    /// let err = store.parse("F (a U").unwrap_err();
    /// assert_eq!(err.to_string(), "expected a formula after `U`, found the end of the input at 6..6");
    /// ```
    pub fn parse(&mut self, text: &str) -> Result<Formula, ParseError> {
        Parser::new(self, text).parse_all()
    }

    /// Parses UTF-8 bytes in Spot's syntax; invalid UTF-8 is a [`ParseErrorKind::InvalidUtf8`]
    /// error spanning the first invalid sequence.
    pub fn parse_bytes(&mut self, bytes: &[u8]) -> Result<Formula, ParseError> {
        match std::str::from_utf8(bytes) {
            Ok(text) => self.parse(text),
            Err(e) => {
                let start = e.valid_up_to();
                let len = e.error_len().unwrap_or(bytes.len() - start);
                Err(ParseError::new(
                    start..start + len,
                    ParseErrorKind::InvalidUtf8,
                ))
            }
        }
    }

    /// Parses LTL2Action's prefix form written as JSON arrays.
    ///
    /// ```
    /// let mut store = siams_ltl::Store::new();
    /// let f = store.parse_prefix(r#"["and", ["eventually", "a"], ["until", ["not", "b"], "c"]]"#).unwrap();
    /// assert_eq!(f, store.parse("F a & (!b U c)").unwrap());
    /// ```
    pub fn parse_prefix(&mut self, text: &str) -> Result<Formula, ParseError> {
        PrefixParser {
            store: self,
            text,
            pos: 0,
        }
        .parse_all()
    }

    /// Parses either syntax: text whose first non-blank character is `[` or `"` and that parses
    /// as the prefix form is read as such; anything else as Spot syntax.
    pub fn parse_any(&mut self, text: &str) -> Result<Formula, ParseError> {
        let trimmed = text.trim_start();
        if trimmed.starts_with('[') {
            self.parse_prefix(text)
        } else {
            self.parse(text)
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Unary(UnaryOp),
    Binary(BinaryOp),
    And,
    Or,
    True,
    False,
    Atom(String),
    LParen,
    RParen,
    End,
}

struct Parser<'s, 't> {
    store: &'s mut Store,
    text: &'t str,
    pos: usize,
    peeked: Option<(Tok, Range<usize>)>,
    depth: usize,
}

/// Binding levels of the binary operators, loosest first.
const LEVEL_IMPLIES: u8 = 0;
const LEVEL_OR: u8 = 1;
const LEVEL_XOR: u8 = 2;
const LEVEL_AND: u8 = 3;
const LEVEL_TEMPORAL: u8 = 4;

fn level_of(tok: &Tok) -> Option<u8> {
    match tok {
        Tok::Binary(BinaryOp::Implies | BinaryOp::Equiv) => Some(LEVEL_IMPLIES),
        Tok::Or => Some(LEVEL_OR),
        Tok::Binary(BinaryOp::Xor) => Some(LEVEL_XOR),
        Tok::And => Some(LEVEL_AND),
        Tok::Binary(_) => Some(LEVEL_TEMPORAL),
        _ => None,
    }
}

fn is_ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

fn is_ident_continue(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

impl<'s, 't> Parser<'s, 't> {
    fn new(store: &'s mut Store, text: &'t str) -> Self {
        Parser {
            store,
            text,
            pos: 0,
            peeked: None,
            depth: 0,
        }
    }

    fn parse_all(mut self) -> Result<Formula, ParseError> {
        if self.peek()?.0 == Tok::End {
            return Err(ParseError::new(
                self.text.len()..self.text.len(),
                ParseErrorKind::Empty,
            ));
        }
        let f = self.parse_level(LEVEL_IMPLIES, None)?;
        let (tok, span) = self.next()?;
        match tok {
            Tok::End => Ok(f),
            Tok::RParen => Err(ParseError::new(
                span,
                ParseErrorKind::Unexpected {
                    found: ")".to_owned(),
                },
            )),
            _ => {
                let found = self.text[span.clone()].to_owned();
                Err(ParseError::new(span, ParseErrorKind::Unexpected { found }))
            }
        }
    }

    fn lex(&mut self) -> Result<(Tok, Range<usize>), ParseError> {
        let bytes = self.text.as_bytes();
        while self.pos < bytes.len() && bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        if start >= bytes.len() {
            return Ok((Tok::End, start..start));
        }
        let rest = &self.text[start..];
        const SYMBOLS: &[(&str, Tok)] = &[
            ("<->", Tok::Binary(BinaryOp::Equiv)),
            ("<=>", Tok::Binary(BinaryOp::Equiv)),
            ("<>", Tok::Unary(UnaryOp::Eventually)),
            ("->", Tok::Binary(BinaryOp::Implies)),
            ("=>", Tok::Binary(BinaryOp::Implies)),
            ("[]", Tok::Unary(UnaryOp::Always)),
            ("()", Tok::Unary(UnaryOp::Next)),
            ("&&", Tok::And),
            ("/\\", Tok::And),
            ("||", Tok::Or),
            ("\\/", Tok::Or),
            ("!", Tok::Unary(UnaryOp::Not)),
            ("~", Tok::Unary(UnaryOp::Not)),
            ("&", Tok::And),
            ("|", Tok::Or),
            ("^", Tok::Binary(BinaryOp::Xor)),
            ("(", Tok::LParen),
            (")", Tok::RParen),
            ("1", Tok::True),
            ("0", Tok::False),
        ];
        for (sym, tok) in SYMBOLS.iter() {
            if rest.starts_with(sym) {
                self.pos += sym.len();
                return Ok((tok.clone(), start..self.pos));
            }
        }
        let c = bytes[start];
        if is_ident_start(c) {
            let mut end = start + 1;
            while end < bytes.len() && is_ident_continue(bytes[end]) {
                end += 1;
            }
            self.pos = end;
            let word = &self.text[start..end];
            let tok = match word {
                "F" => Tok::Unary(UnaryOp::Eventually),
                "G" => Tok::Unary(UnaryOp::Always),
                "X" => Tok::Unary(UnaryOp::Next),
                "U" => Tok::Binary(BinaryOp::Until),
                "R" | "V" => Tok::Binary(BinaryOp::Release),
                "W" => Tok::Binary(BinaryOp::WeakUntil),
                "M" => Tok::Binary(BinaryOp::StrongRelease),
                "xor" => Tok::Binary(BinaryOp::Xor),
                "true" | "True" => Tok::True,
                "false" | "False" => Tok::False,
                _ => Tok::Atom(word.to_owned()),
            };
            return Ok((tok, start..end));
        }
        if c == b'"' {
            let mut name = String::new();
            let mut chars = rest.char_indices().skip(1);
            while let Some((i, ch)) = chars.next() {
                match ch {
                    '"' => {
                        self.pos = start + i + 1;
                        return Ok((Tok::Atom(name), start..self.pos));
                    }
                    '\\' => match chars.next() {
                        Some((_, escaped)) => name.push(escaped),
                        None => break,
                    },
                    other => name.push(other),
                }
            }
            return Err(ParseError::new(
                start..self.text.len(),
                ParseErrorKind::UnterminatedQuote,
            ));
        }
        let ch = rest.chars().next().unwrap_or('\u{fffd}');
        Err(ParseError::new(
            start..start + ch.len_utf8(),
            ParseErrorKind::UnknownCharacter(ch),
        ))
    }

    fn peek(&mut self) -> Result<&(Tok, Range<usize>), ParseError> {
        if self.peeked.is_none() {
            let t = self.lex()?;
            self.peeked = Some(t);
        }
        Ok(self.peeked.as_ref().expect("peeked was just filled"))
    }

    fn next(&mut self) -> Result<(Tok, Range<usize>), ParseError> {
        match self.peeked.take() {
            Some(t) => Ok(t),
            None => self.lex(),
        }
    }

    fn text_of(&self, tok: &Tok, span: &Range<usize>) -> Option<String> {
        match tok {
            Tok::End => None,
            _ => Some(self.text[span.clone()].to_owned()),
        }
    }

    fn enter(&mut self, span: &Range<usize>) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_SYNTAX_NESTING {
            return Err(ParseError::new(span.clone(), ParseErrorKind::TextTooDeep));
        }
        Ok(())
    }

    /// Checks a freshly built formula against the nesting limit.
    fn checked(&self, f: Formula, span: &Range<usize>) -> Result<Formula, ParseError> {
        if self.store.depth(f) > MAX_NESTING {
            return Err(ParseError::new(span.clone(), ParseErrorKind::TooDeep));
        }
        Ok(f)
    }

    /// Parses a formula whose loosest operator binds at `min_level` or tighter, by precedence
    /// climbing (two stack frames per nesting level). `after` names the operator this formula
    /// is the operand of, for error messages.
    fn parse_level(&mut self, min_level: u8, after: Option<&str>) -> Result<Formula, ParseError> {
        let mut lhs = self.parse_unary(after)?;
        loop {
            let (tok, span) = self.peek()?.clone();
            let Some(level) = level_of(&tok).filter(|&l| l >= min_level) else {
                return Ok(lhs);
            };
            self.next()?;
            let symbol = self.text[span.clone()].to_owned();
            lhs = match tok {
                Tok::And | Tok::Or => {
                    // Collect the whole run of `&` (or `|`) so the n-ary node is built once.
                    let mut operands = vec![lhs, self.parse_level(level + 1, Some(&symbol))?];
                    while self.peek()?.0 == tok {
                        let (_, op_span) = self.next()?;
                        let symbol = self.text[op_span].to_owned();
                        operands.push(self.parse_level(level + 1, Some(&symbol))?);
                    }
                    let op = if tok == Tok::And {
                        NaryOp::And
                    } else {
                        NaryOp::Or
                    };
                    self.store.nary(op, &operands)
                }
                Tok::Binary(op) => {
                    let right_assoc = level == LEVEL_IMPLIES || level == LEVEL_TEMPORAL;
                    self.enter(&span)?;
                    let rhs_level = if right_assoc { level } else { level + 1 };
                    let rhs = self.parse_level(rhs_level, Some(&symbol))?;
                    self.depth -= 1;
                    self.store.binary(op, lhs, rhs)
                }
                _ => unreachable!("level_of only accepts binary operators"),
            };
            lhs = self.checked(lhs, &span)?;
        }
    }

    fn parse_unary(&mut self, after: Option<&str>) -> Result<Formula, ParseError> {
        let (tok, span) = self.next()?;
        match tok {
            Tok::Unary(op) => {
                self.enter(&span)?;
                let symbol = self.text[span.clone()].to_owned();
                let operand = self.parse_unary(Some(&symbol))?;
                self.depth -= 1;
                let f = self.store.unary(op, operand);
                self.checked(f, &span)
            }
            Tok::LParen => {
                self.enter(&span)?;
                let inner = self.parse_level(LEVEL_IMPLIES, Some("("))?;
                self.depth -= 1;
                let (close, close_span) = self.next()?;
                if close != Tok::RParen {
                    let found = self.text_of(&close, &close_span);
                    return Err(ParseError::new(
                        span,
                        ParseErrorKind::UnclosedParen { found },
                    ));
                }
                Ok(inner)
            }
            Tok::True => Ok(self.store.tt()),
            Tok::False => Ok(self.store.ff()),
            Tok::Atom(name) => self
                .store
                .atom_named(&name)
                .map_err(|e| ParseError::new(span, e.into())),
            other => {
                let found = self.text_of(&other, &span);
                Err(ParseError::new(
                    span,
                    ParseErrorKind::ExpectedFormula {
                        after: after.map(str::to_owned),
                        found,
                    },
                ))
            }
        }
    }
}

/// A small JSON reader for the prefix form: arrays, strings and the literals `true`/`false`,
/// with byte spans for every error.
struct PrefixParser<'s, 't> {
    store: &'s mut Store,
    text: &'t str,
    pos: usize,
}

impl PrefixParser<'_, '_> {
    fn error<T>(&self, span: Range<usize>, message: impl Into<String>) -> Result<T, ParseError> {
        Err(ParseError::new(
            span,
            ParseErrorKind::Prefix(message.into()),
        ))
    }

    fn skip_ws(&mut self) {
        let bytes = self.text.as_bytes();
        while self.pos < bytes.len() && bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn parse_all(mut self) -> Result<Formula, ParseError> {
        self.skip_ws();
        if self.pos >= self.text.len() {
            return Err(ParseError::new(self.pos..self.pos, ParseErrorKind::Empty));
        }
        let f = self.formula(0)?;
        self.skip_ws();
        if self.pos < self.text.len() {
            return self.error(
                self.pos..self.text.len(),
                "unexpected text after the formula",
            );
        }
        Ok(f)
    }

    /// A JSON string starting at `self.pos` (which holds `"`).
    fn string(&mut self) -> Result<(String, Range<usize>), ParseError> {
        let start = self.pos;
        let mut out = String::new();
        let mut chars = self.text[start + 1..].char_indices();
        while let Some((i, c)) = chars.next() {
            match c {
                '"' => {
                    self.pos = start + 1 + i + 1;
                    return Ok((out, start..self.pos));
                }
                '\\' => {
                    let Some((j, e)) = chars.next() else { break };
                    match e {
                        '"' | '\\' | '/' => out.push(e),
                        'n' => out.push('\n'),
                        't' => out.push('\t'),
                        'r' => out.push('\r'),
                        'b' => out.push('\u{8}'),
                        'f' => out.push('\u{c}'),
                        'u' => {
                            let hex_start = start + 1 + j + 1;
                            let hex = self.text.get(hex_start..hex_start + 4);
                            let code = hex
                                .and_then(|h| u32::from_str_radix(h, 16).ok())
                                .and_then(char::from_u32);
                            match code {
                                Some(ch) => out.push(ch),
                                None => {
                                    return self.error(
                                        start + 1 + j - 1..(hex_start + 4).min(self.text.len()),
                                        "invalid \\u escape (surrogate pairs are not supported)",
                                    );
                                }
                            }
                            for _ in 0..4 {
                                chars.next();
                            }
                        }
                        _ => {
                            return self.error(
                                start + 1 + j - 1..start + 1 + j + e.len_utf8(),
                                format!("invalid escape `\\{e}`"),
                            );
                        }
                    }
                }
                _ => out.push(c),
            }
        }
        self.error(start..self.text.len(), "this string is never closed")
    }

    /// Reads the operands of the array opened at `start` (up to and including its `]`) into
    /// `out`, returning how many the array itself lists. The operands of nested arrays of the
    /// same `and`/`or` go into `out` too, so a chain like LTL2Action's
    /// `["and", a, ["and", b, c]]` is built as one n-ary node, exactly as `a & b & c` is. Those
    /// nested arrays are followed with an explicit stack, so a conjunction of any width reads
    /// back from its (right-nested) prefix form.
    fn operands(
        &mut self,
        op: Operator,
        name: &str,
        start: usize,
        depth: usize,
        out: &mut Vec<Formula>,
    ) -> Result<usize, ParseError> {
        // (where the array starts, how many operands it lists so far), innermost last.
        let mut open = vec![(start, 0usize)];
        loop {
            self.skip_ws();
            let here = self.pos;
            let innermost = open.len() - 1;
            match self.text[here..].chars().next() {
                Some(']') => {
                    self.pos += 1;
                    let (array_start, direct) = open.pop().expect("an array is open");
                    if open.is_empty() {
                        return Ok(direct);
                    }
                    if direct < 2 {
                        return self.error(
                            array_start..self.pos,
                            format!("`{name}` takes 2 or more operands, found {direct}"),
                        );
                    }
                }
                Some(',') => {
                    self.pos += 1;
                    open[innermost].1 += 1;
                    if matches!(op, Operator::Nary(_)) && self.opens_array_of(name) {
                        self.skip_ws();
                        let inner_start = self.pos;
                        self.pos += 1; // `[`
                        self.skip_ws();
                        self.string()?;
                        open.push((inner_start, 0));
                    } else {
                        out.push(self.formula(depth + 1)?);
                    }
                }
                Some(c) => {
                    return self.error(
                        here..here + c.len_utf8(),
                        format!("expected `,` or `]` in the `{name}` array"),
                    );
                }
                None => {
                    let array_start = open[innermost].0;
                    return self.error(
                        array_start..array_start + 1,
                        "this array is never closed: expected `]`",
                    );
                }
            }
        }
    }

    /// Whether the next value is an array headed by operator `name` (consumes nothing).
    fn opens_array_of(&mut self, name: &str) -> bool {
        let saved = self.pos;
        self.skip_ws();
        let mut found = false;
        if self.text[self.pos..].starts_with('[') {
            self.pos += 1;
            self.skip_ws();
            if self.text[self.pos..].starts_with('"') {
                found = matches!(self.string(), Ok((head, _)) if head == name);
            }
        }
        self.pos = saved;
        found
    }

    fn formula(&mut self, depth: usize) -> Result<Formula, ParseError> {
        self.skip_ws();
        let start = self.pos;
        if depth > MAX_NESTING {
            return Err(ParseError::new(start..start + 1, ParseErrorKind::TooDeep));
        }
        let rest = &self.text[start..];
        if rest.starts_with('"') {
            let (name, span) = self.string()?;
            return match name.as_str() {
                "True" | "true" => Ok(self.store.tt()),
                "False" | "false" => Ok(self.store.ff()),
                _ => self
                    .store
                    .atom_named(&name)
                    .map_err(|e| ParseError::new(span, e.into())),
            };
        }
        for (word, value) in [("true", true), ("false", false)] {
            if rest.starts_with(word) {
                self.pos += word.len();
                return Ok(if value {
                    self.store.tt()
                } else {
                    self.store.ff()
                });
            }
        }
        if !rest.starts_with('[') {
            let end = rest
                .char_indices()
                .nth(1)
                .map_or(self.text.len(), |(i, _)| start + i);
            return if rest.is_empty() {
                self.error(
                    start..start,
                    "expected a formula (a string or an array), found the end of the input",
                )
            } else {
                self.error(
                    start..end,
                    "expected a formula: a proposition as a string, or an array [operator, operands…]",
                )
            };
        }
        self.pos += 1;
        self.skip_ws();
        if !self.text[self.pos..].starts_with('"') {
            return self.error(
                start..self.pos + 1,
                "an array must start with an operator name as a string, e.g. [\"eventually\", \"a\"]",
            );
        }
        let (name, name_span) = self.string()?;
        let Some(op) = Operator::ALL
            .iter()
            .copied()
            .find(|o| o.prefix_name() == name)
        else {
            let names: Vec<_> = Operator::ALL.iter().map(|o| o.prefix_name()).collect();
            return self.error(
                name_span,
                format!(
                    "unknown operator `{name}`; expected one of {}",
                    names.join(", ")
                ),
            );
        };
        let mut operands = Vec::new();
        let direct = self.operands(op, &name, start, depth, &mut operands)?;
        let span = start..self.pos;
        let arity_error = |expected: &str| {
            Err(ParseError::new(
                span.clone(),
                ParseErrorKind::Prefix(format!("`{name}` takes {expected}, found {direct}")),
            ))
        };
        let f = match op {
            Operator::Unary(u) => {
                if operands.len() != 1 {
                    return arity_error("1 operand");
                }
                self.store.unary(u, operands[0])
            }
            Operator::Binary(b) => {
                if operands.len() != 2 {
                    return arity_error("2 operands");
                }
                self.store.binary(b, operands[0], operands[1])
            }
            Operator::Nary(n) => {
                if direct < 2 {
                    return arity_error("2 or more operands");
                }
                self.store.nary(n, &operands)
            }
        };
        if self.store.depth(f) > MAX_NESTING {
            return Err(ParseError::new(span, ParseErrorKind::TooDeep));
        }
        Ok(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> (Store, Formula) {
        let mut s = Store::new();
        let f = s
            .parse(text)
            .unwrap_or_else(|e| panic!("{text:?} failed: {e}"));
        (s, f)
    }

    fn same(a: &str, b: &str) {
        let mut s = Store::new();
        let fa = s.parse(a).unwrap();
        let fb = s.parse(b).unwrap();
        assert_eq!(fa, fb, "{a:?} vs {b:?}");
    }

    fn err(text: &str) -> ParseError {
        Store::new().parse(text).unwrap_err()
    }

    #[test]
    fn spellings_are_equivalent() {
        same("!a", "~a");
        same("F a", "<> a");
        same("G a", "[] a");
        same("X a", "() a");
        same("a R b", "a V b");
        same("a & b", "a && b");
        same("a & b", r"a /\ b");
        same("a | b", "a || b");
        same("a | b", r"a \/ b");
        same("a -> b", "a => b");
        same("a <-> b", "a <=> b");
        same("a xor b", "a ^ b");
        same("true", "1");
        same("false", "0");
        same("\"a\"", "a");
        same("True", "true");
        same("False", "0");
    }

    #[test]
    fn precedence_follows_spot() {
        same("a U b U c", "a U (b U c)");
        same("a -> b -> c", "a -> (b -> c)");
        same("a | b & c", "a | (b & c)");
        same("a xor b & c", "a xor (b & c)");
        same("a | b xor c", "a | (b xor c)");
        same("a & b U c", "a & (b U c)");
        same("F a U b", "(F a) U b");
        same("!a U b", "(!a) U b");
        same("a -> b | c", "a -> (b | c)");
        same("a <-> b -> c", "a <-> (b -> c)");
        same("a xor b xor c", "(a xor b) xor c");
    }

    #[test]
    fn error_after_operator_names_it_and_its_position() {
        let e = err("F (a U");
        assert_eq!(e.span, 6..6);
        assert_eq!(
            e.to_string(),
            "expected a formula after `U`, found the end of the input at 6..6"
        );
        let e = err("a U ) b");
        assert_eq!(e.span, 4..5);
        assert!(e.to_string().contains("after `U`, found `)`"));
    }

    #[test]
    fn errors_for_malformed_input() {
        assert_eq!(err("").kind, ParseErrorKind::Empty);
        assert_eq!(err("   ").kind, ParseErrorKind::Empty);
        assert_eq!(
            err("(a & b").kind,
            ParseErrorKind::UnclosedParen { found: None }
        );
        assert_eq!(err("(a & b").span, 0..1);
        assert!(matches!(err("a b").kind, ParseErrorKind::Unexpected { .. }));
        assert_eq!(err("a b").span, 2..3);
        assert!(matches!(err("a )").kind, ParseErrorKind::Unexpected { .. }));
        assert_eq!(err("a $ b").kind, ParseErrorKind::UnknownCharacter('$'));
        assert_eq!(err("a & é").span, 4..6);
        assert_eq!(err("\"abc").kind, ParseErrorKind::UnterminatedQuote);
        assert_eq!(err("\"\"").kind, ParseErrorKind::EmptyProposition);
        assert_eq!(
            err("a & \"True\"").kind,
            ParseErrorKind::ReservedName("True".into())
        );
        assert!(matches!(
            err("& a").kind,
            ParseErrorKind::ExpectedFormula { .. }
        ));
        assert!(matches!(
            err("U").kind,
            ParseErrorKind::ExpectedFormula { .. }
        ));
        assert!(matches!(
            err("F").kind,
            ParseErrorKind::ExpectedFormula { .. }
        ));
        assert!(matches!(
            err("!!").kind,
            ParseErrorKind::ExpectedFormula { .. }
        ));
    }

    #[test]
    fn invalid_utf8_is_an_error_with_its_span() {
        let e = Store::new().parse_bytes(b"a & \xff b").unwrap_err();
        assert_eq!(e.kind, ParseErrorKind::InvalidUtf8);
        assert_eq!(e.span, 4..5);
        assert!(Store::new().parse_bytes(b"F a").is_ok());
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        // Regression: brackets too deep were reported as operators, with the operators' limit.
        let deep = format!("{}a{}", "(".repeat(10_000), ")".repeat(10_000));
        assert_eq!(err(&deep).kind, ParseErrorKind::TextTooDeep);
        let message = ParseErrorKind::TextTooDeep.to_string();
        assert!(
            message.contains("parentheses") && message.contains("256"),
            "{message}"
        );
        let just_too_deep = format!("{}a", "X ".repeat(MAX_NESTING + 1));
        assert_eq!(err(&just_too_deep).kind, ParseErrorKind::TooDeep);
        let ok = format!("{}a{}", "(".repeat(250), ")".repeat(250));
        parse(&ok);
        let too_deep = |kind: ParseErrorKind| {
            matches!(kind, ParseErrorKind::TooDeep | ParseErrorKind::TextTooDeep)
        };
        let nexts = format!("{}a", "X ".repeat(10_000));
        assert!(too_deep(err(&nexts).kind));
        let untils = vec!["a"; 5000].join(" U ");
        assert!(too_deep(err(&untils).kind));
        let xors = (0..5000)
            .map(|i| format!("p{}", i % 200))
            .collect::<Vec<_>>()
            .join(" xor ");
        assert!(too_deep(err(&xors).kind));
    }

    #[test]
    fn long_flat_input_parses() {
        let long = vec!["a"; 2_000_000].join(" & ");
        assert!(long.len() > 7_000_000);
        let (s, f) = parse(&long);
        assert_eq!(s.size(f), 1);
        let many = (0..200)
            .map(|i| format!("p{i}"))
            .collect::<Vec<_>>()
            .join(" | ");
        let (s, f) = parse(&many);
        assert_eq!(s.props_of(f).len(), 200);
    }

    #[test]
    fn too_many_propositions_is_an_error() {
        let many = (0..300)
            .map(|i| format!("p{i}"))
            .collect::<Vec<_>>()
            .join(" | ");
        assert_eq!(err(&many).kind, ParseErrorKind::TooManyPropositions);
    }

    #[test]
    fn prefix_form_parses_ltl2action_tuples() {
        let mut s = Store::new();
        let f = s
            .parse_prefix(r#"["and", ["eventually", "a"], ["until", ["not", "b"], "c"]]"#)
            .unwrap();
        assert_eq!(f, s.parse("F a & (!b U c)").unwrap());
        assert_eq!(s.parse_prefix("\"True\"").unwrap(), s.tt());
        assert_eq!(s.parse_prefix("false").unwrap(), s.ff());
        let g = s.parse_prefix(r#"["or", "a", "b", "c"]"#).unwrap();
        assert_eq!(g, s.parse("a | b | c").unwrap());
        assert_eq!(
            s.parse_any(r#" ["next", "a"]"#).unwrap(),
            s.parse("X a").unwrap()
        );
    }

    #[test]
    fn prefix_errors_carry_spans() {
        let mut s = Store::new();
        let e = s.parse_prefix(r#"["evently", "a"]"#).unwrap_err();
        assert_eq!(e.span, 1..10);
        assert!(e.to_string().contains("unknown operator `evently`"));
        let e = s.parse_prefix(r#"["until", "a"]"#).unwrap_err();
        assert!(e.to_string().contains("`until` takes 2 operands, found 1"));
        let e = s.parse_prefix(r#"["not", "a""#).unwrap_err();
        assert!(e.to_string().contains("never closed"));
        let e = s.parse_prefix(r#"["not", 3]"#).unwrap_err();
        assert_eq!(e.span, 8..9);
        let deep = format!("{}\"a\"{}", "[\"not\",".repeat(5000), "]".repeat(5000));
        assert_eq!(
            s.parse_prefix(&deep).unwrap_err().kind,
            ParseErrorKind::TooDeep
        );
        assert!(s.parse_prefix(r#"["next", "a"] x"#).is_err());
        let e = s.parse_prefix(r#"["and", "a", ["and", "b"]]"#).unwrap_err();
        assert!(
            e.to_string()
                .contains("`and` takes 2 or more operands, found 1"),
            "{e}"
        );
    }
}
