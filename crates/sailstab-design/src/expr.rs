//! The formulas of a design file: numbers, names, `+ - * / ^`, unary minus,
//! parentheses and the functions sin cos tan asin acos atan atan2 sqrt exp
//! ln abs (and the constant `pi`), parsed once by a Pratt parser and
//! compiled into a flat stack program whose names are resolved to slots, so
//! that an evaluation walks no tree and looks up no name. It runs over any
//! [`Scalar`]: dual numbers flow through it, so the derivatives of a
//! design's equations are exact, as for the hand-typed models.
//!
//! Precedence, lowest first: `+ -`; `* /`; unary `-`; `^` (right
//! associative, so `-x^2` is −(x²) and `2^3^2` is 2⁹).

use crate::functions::{function, un, Bin, Function, Un, FUNCTIONS};
use sailstab_model::sail::{c, Scalar};
use std::fmt;

/// Why a formula does not parse or names what it may not.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FormulaError {
    /// Byte offset into the formula where the problem is.
    pub offset: usize,
    pub message: String,
}

impl fmt::Display for FormulaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for FormulaError {}

/// The deepest evaluation stack a formula may need (and the deepest
/// nesting of parentheses, function calls and operators of rising
/// precedence).
pub const MAX_DEPTH: usize = 64;

/// The longest formula, in bytes of its text (a sum of some 30,000 terms).
pub const MAX_FORMULA_BYTES: usize = 65_536;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Op {
    Const(f64),
    Var(usize),
    Add,
    Sub,
    Mul,
    Div,
    Neg,
    /// x^n for a constant integer n.
    PowI(i32),
    /// x^a for a constant a.
    PowF(f64),
    /// x^y.
    Pow,
    Atan2,
    Call(Un),
}

/// A compiled formula.
#[derive(Debug, Clone, PartialEq)]
pub struct Formula {
    code: Vec<Op>,
    /// The deepest evaluation stack it needs.
    depth: usize,
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Num(f64),
    Name(String),
    Op(char),
    Comma,
    Open,
    Close,
    End,
}

struct Lexer<'a> {
    text: &'a str,
    pos: usize,
}

impl Lexer<'_> {
    /// The next token and its offset.
    fn next(&mut self) -> Result<(Token, usize), FormulaError> {
        let bytes = self.text.as_bytes();
        while self.pos < bytes.len() && (bytes[self.pos] as char).is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        let Some(ch) = self.text[self.pos..].chars().next() else {
            return Ok((Token::End, start));
        };
        if ch.is_ascii_digit() || ch == '.' {
            let mut end = self.pos;
            let mut seen_e = false;
            while end < bytes.len() {
                let b = bytes[end] as char;
                if b.is_ascii_digit() || b == '.' {
                    end += 1;
                } else if (b == 'e' || b == 'E') && !seen_e {
                    seen_e = true;
                    end += 1;
                    if end < bytes.len() && (bytes[end] == b'+' || bytes[end] == b'-') {
                        end += 1;
                    }
                } else {
                    break;
                }
            }
            let s = &self.text[self.pos..end];
            let v: f64 = s.parse().map_err(|_| FormulaError {
                offset: start,
                message: format!("'{s}' is not a number"),
            })?;
            self.pos = end;
            return Ok((Token::Num(v), start));
        }
        if ch.is_ascii_alphabetic() || ch == '_' {
            let mut end = self.pos;
            while end < bytes.len()
                && ((bytes[end] as char).is_ascii_alphanumeric() || bytes[end] == b'_')
            {
                end += 1;
            }
            let name = self.text[self.pos..end].to_string();
            self.pos = end;
            return Ok((Token::Name(name), start));
        }
        self.pos += ch.len_utf8();
        let t = match ch {
            '+' | '-' | '*' | '/' | '^' => Token::Op(ch),
            ',' => Token::Comma,
            '(' => Token::Open,
            ')' => Token::Close,
            other => {
                return Err(FormulaError {
                    offset: start,
                    message: format!("unexpected '{other}'"),
                })
            }
        };
        Ok((t, start))
    }
}

/// The parser, which writes the postfix code as it reads: no syntax tree
/// is built, so a long formula costs no recursion (only nesting does, up
/// to [`MAX_DEPTH`]).
struct Parser<'a, 'n> {
    lexer: Lexer<'a>,
    token: Token,
    at: usize,
    names: &'n [&'n str],
    depth: usize,
    code: Vec<Op>,
}

impl Parser<'_, '_> {
    fn advance(&mut self) -> Result<(), FormulaError> {
        let (t, at) = self.lexer.next()?;
        self.token = t;
        self.at = at;
        Ok(())
    }

    fn error<T>(&self, message: impl Into<String>) -> Result<T, FormulaError> {
        Err(FormulaError {
            offset: self.at,
            message: message.into(),
        })
    }

    fn found(&self) -> String {
        match &self.token {
            Token::Num(v) => format!("the number {v}"),
            Token::Name(n) => format!("'{n}'"),
            Token::Op(c) => format!("'{c}'"),
            Token::Comma => "','".into(),
            Token::Open => "'('".into(),
            Token::Close => "')'".into(),
            Token::End => "the end of the formula".into(),
        }
    }

    /// An expression whose operators bind tighter than `min`, appended to
    /// the code.
    fn expr(&mut self, min: u8) -> Result<(), FormulaError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return self.error("the formula is nested too deeply");
        }
        self.prefix()?;
        loop {
            let (op, prec, right) = match self.token {
                Token::Op(c @ ('+' | '-')) => (c, 1, false),
                Token::Op(c @ ('*' | '/')) => (c, 2, false),
                Token::Op('^') => ('^', 4, true),
                _ => break,
            };
            if prec < min {
                break;
            }
            self.advance()?;
            let start = self.code.len();
            self.expr(if right { prec } else { prec + 1 })?;
            let op = match op {
                '+' => Op::Add,
                '-' => Op::Sub,
                '*' => Op::Mul,
                '/' => Op::Div,
                // A constant exponent (a number alone, as written) is a
                // specialised power.
                _ => match self.code[start..] {
                    [Op::Const(e)] => {
                        self.code.truncate(start);
                        if e == e.trunc() && e.abs() <= 64.0 {
                            Op::PowI(e as i32)
                        } else {
                            Op::PowF(e)
                        }
                    }
                    _ => Op::Pow,
                },
            };
            self.code.push(op);
        }
        self.depth -= 1;
        Ok(())
    }

    fn prefix(&mut self) -> Result<(), FormulaError> {
        match self.token.clone() {
            Token::Num(v) => {
                self.advance()?;
                self.code.push(Op::Const(v));
                Ok(())
            }
            Token::Op('-') => {
                self.advance()?;
                // Unary minus binds looser than ^: −x² is −(x²).
                self.expr(3)?;
                self.code.push(Op::Neg);
                Ok(())
            }
            Token::Op('+') => {
                self.advance()?;
                self.expr(3)
            }
            Token::Open => {
                let open = self.at;
                self.advance()?;
                self.expr(0)?;
                if self.token != Token::Close {
                    // At the '(' left open, not where the formula ran out.
                    return Err(FormulaError {
                        offset: open,
                        message: format!(
                            "this '(' is not closed: expected ')', found {}",
                            self.found()
                        ),
                    });
                }
                self.advance()
            }
            Token::Name(name) => {
                let at = self.at;
                self.advance()?;
                if self.token == Token::Open {
                    let Some(arity) = function(&name).map(Function::arity) else {
                        let known: Vec<&str> = FUNCTIONS.iter().map(|(f, _)| *f).collect();
                        return Err(FormulaError {
                            offset: at,
                            message: format!(
                                "'{name}' is not a function (they are {})",
                                known.join(", ")
                            ),
                        });
                    };
                    let open = self.at;
                    self.advance()?;
                    self.expr(0)?;
                    let mut args = 1;
                    while self.token == Token::Comma {
                        self.advance()?;
                        self.expr(0)?;
                        args += 1;
                    }
                    if self.token != Token::Close {
                        return Err(FormulaError {
                            offset: open,
                            message: format!(
                                "the '(' of {name} is not closed: expected ',' or ')' in its arguments, found {}",
                                self.found()
                            ),
                        });
                    }
                    self.advance()?;
                    if args != arity {
                        return Err(FormulaError {
                            offset: at,
                            message: format!(
                                "{name} takes {arity} argument{}, not {args}",
                                if arity == 1 { "" } else { "s" },
                            ),
                        });
                    }
                    self.code.push(call(&name));
                    return Ok(());
                }
                if name == "pi" {
                    self.code.push(Op::Const(std::f64::consts::PI));
                    return Ok(());
                }
                match self.names.iter().position(|n| *n == name) {
                    Some(i) => {
                        self.code.push(Op::Var(i));
                        Ok(())
                    }
                    None => {
                        let message = if function(&name).is_some() {
                            format!("expected '(' after the function {name}")
                        } else {
                            format!(
                                "unknown name '{name}' (the names here are {})",
                                if self.names.is_empty() {
                                    "none".to_string()
                                } else {
                                    self.names.join(", ")
                                }
                            )
                        };
                        Err(FormulaError {
                            offset: at,
                            message,
                        })
                    }
                }
            }
            _ => self.error(format!(
                "expected a number, a name or '(', found {}",
                self.found()
            )),
        }
    }
}

impl Formula {
    /// Parses and compiles `text`, whose names are `names` (slot i of the
    /// evaluation's values is `names[i]`).
    /// A formula longer than [`MAX_FORMULA_BYTES`] is refused.
    pub fn parse(text: &str, names: &[&str]) -> Result<Formula, FormulaError> {
        if text.len() > MAX_FORMULA_BYTES {
            return Err(FormulaError {
                offset: 0,
                message: format!(
                    "the formula is {} bytes long: at most {MAX_FORMULA_BYTES} are allowed",
                    text.len()
                ),
            });
        }
        let mut p = Parser {
            lexer: Lexer { text, pos: 0 },
            token: Token::End,
            at: 0,
            names,
            depth: 0,
            code: Vec::new(),
        };
        p.advance()?;
        p.expr(0)?;
        if p.token != Token::End {
            return p.error(format!(
                "expected an operator or the end, found {}",
                p.found()
            ));
        }
        let f = Formula::from_code(p.code);
        if f.depth > MAX_DEPTH {
            return Err(FormulaError {
                offset: 0,
                message: "the formula is nested too deeply".into(),
            });
        }
        Ok(f)
    }

    /// The formula of postfix `code` and its stack depth.
    fn from_code(code: Vec<Op>) -> Formula {
        let (mut depth, mut deepest) = (0usize, 0usize);
        for op in &code {
            match op {
                Op::Const(_) | Op::Var(_) => depth += 1,
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow | Op::Atan2 => depth -= 1,
                _ => {}
            }
            deepest = deepest.max(depth);
        }
        Formula {
            code,
            depth: deepest,
        }
    }

    /// The postfix code (for [`super::graph`], which rebuilds it as a graph).
    pub(super) fn code(&self) -> &[Op] {
        &self.code
    }

    /// The slots (indices into the names) the formula reads, ascending.
    pub fn uses(&self) -> Vec<usize> {
        let mut uses: Vec<usize> = self
            .code
            .iter()
            .filter_map(|op| match op {
                Op::Var(i) => Some(*i),
                _ => None,
            })
            .collect();
        uses.sort_unstable();
        uses.dedup();
        uses
    }

    /// The formula's value with slot i = `values[i]`.
    pub fn eval<D: Scalar>(&self, values: &[D]) -> D {
        self.eval_with(|i| values[i])
    }

    /// The formula's value with the slots `q`, then `v`, then `x` (a
    /// design's coordinates, velocities and beam position, its parameters
    /// bound); a slot beyond them reads 0.
    pub fn eval_at<D: Scalar>(&self, q: &[D], v: &[D], x: D) -> D {
        let n = q.len();
        self.eval_with(|i| {
            if i < n {
                q[i]
            } else if i < 2 * n {
                v.get(i - n).copied().unwrap_or(D::zero())
            } else {
                x
            }
        })
    }

    fn eval_with<D: Scalar>(&self, read: impl Fn(usize) -> D) -> D {
        // A stack no deeper than needed: it is initialised on every call,
        // and a dual number of the Jacobian's is some hundred bytes.
        match self.depth {
            0..=4 => self.run::<D, 4>(read),
            5..=8 => self.run::<D, 8>(read),
            9..=16 => self.run::<D, 16>(read),
            _ => self.run::<D, MAX_DEPTH>(read),
        }
    }

    fn run<D: Scalar, const M: usize>(&self, read: impl Fn(usize) -> D) -> D {
        let mut stack = [D::zero(); M];
        let mut top = 0;
        for op in &self.code {
            match *op {
                Op::Const(v) => {
                    stack[top] = c(v);
                    top += 1;
                }
                Op::Var(i) => {
                    stack[top] = read(i);
                    top += 1;
                }
                op => top = apply(op, &mut stack, top),
            }
        }
        stack[0]
    }
}

impl Formula {
    /// The formula with the slots `first..first + values.len()` fixed to
    /// `values` (a design's parameters at one point), the later slots moved
    /// down to close the gap, and every constant subexpression folded
    /// (`(1 - epsilon)/2` becomes one number; a constant exponent becomes
    /// a specialised power). Its value is the unbound formula's with those
    /// slots set to `values` (tested).
    pub fn bind(&self, first: usize, values: &[f64]) -> Formula {
        let end = first + values.len();
        let mut code: Vec<Op> = Vec::with_capacity(self.code.len());
        for op in &self.code {
            let op = match *op {
                Op::Var(i) if (first..end).contains(&i) => Op::Const(values[i - first]),
                Op::Var(i) if i >= end => Op::Var(i - values.len()),
                op => op,
            };
            push_folded(&mut code, op);
        }
        Formula::from_code(code)
    }

    /// [`Formula::bind`] without folding: every operation of the formula
    /// stays for the evaluation's scalar to run (in ball arithmetic, its
    /// rounding is then bounded; a folded constant's is not).
    pub fn bind_unfolded(&self, first: usize, values: &[f64]) -> Formula {
        let end = first + values.len();
        let code = self
            .code
            .iter()
            .map(|op| match *op {
                Op::Var(i) if (first..end).contains(&i) => Op::Const(values[i - first]),
                Op::Var(i) if i >= end => Op::Var(i - values.len()),
                op => op,
            })
            .collect();
        Formula::from_code(code)
    }

    /// The formula's value if it reads no slot.
    pub fn constant(&self) -> Option<f64> {
        match self.code.as_slice() {
            [Op::Const(v)] => Some(*v),
            _ => None,
        }
    }
}

/// Applies the operator `op` to the top of `stack` (`top` entries), and
/// returns the new number of entries.
#[inline]
fn apply<D: Scalar>(op: Op, stack: &mut [D], top: usize) -> usize {
    match op {
        // Operands are pushed by the caller.
        Op::Const(_) | Op::Var(_) => debug_assert!(false, "an operand is not an operator"),
        Op::Neg => stack[top - 1] = -stack[top - 1],
        Op::PowI(n) => stack[top - 1] = stack[top - 1].powi(n),
        Op::PowF(a) => stack[top - 1] = stack[top - 1].powf(a),
        Op::Call(f) => stack[top - 1] = un(f, stack[top - 1]),
        Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow | Op::Atan2 => {
            let (a, b) = (stack[top - 2], stack[top - 1]);
            stack[top - 2] = match op {
                Op::Add => a + b,
                Op::Sub => a - b,
                Op::Mul => a * b,
                Op::Div => a / b,
                Op::Pow => a.powd(b),
                _ => a.atan2(b),
            };
            return top - 1;
        }
    }
    top
}

/// Appends `op` to postfix `code`, evaluating it at once where its operands
/// are constants (the same f64 operations `eval` would run).
fn push_folded(code: &mut Vec<Op>, op: Op) {
    let n = code.len();
    let last = |k: usize| match code.get(n.wrapping_sub(k)) {
        Some(Op::Const(v)) if n >= k => Some(*v),
        _ => None,
    };
    match op {
        Op::Neg | Op::PowI(_) | Op::PowF(_) | Op::Call(_) => {
            if let Some(a) = last(1) {
                let mut stack = [a];
                apply(op, &mut stack, 1);
                code[n - 1] = Op::Const(stack[0]);
                return;
            }
        }
        Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow | Op::Atan2 => {
            if let (Some(a), Some(b)) = (last(2), last(1)) {
                let mut stack = [a, b];
                apply(op, &mut stack, 2);
                code.truncate(n - 2);
                code.push(Op::Const(stack[0]));
                return;
            }
            if let (Op::Pow, Some(e)) = (op, last(1)) {
                code[n - 1] = if e == e.trunc() && e.abs() <= 64.0 {
                    Op::PowI(e as i32)
                } else {
                    Op::PowF(e)
                };
                return;
            }
        }
        Op::Const(_) | Op::Var(_) => {}
    }
    code.push(op);
}

/// The operation of the function `name` (one of [`FUNCTIONS`]).
fn call(name: &str) -> Op {
    match function(name) {
        Some(Function::Unary(f)) => Op::Call(f),
        Some(Function::Binary(Bin::Atan2)) => Op::Atan2,
        _ => Op::Pow,
    }
}

/// The 1-based line and column of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    // (An offset inside a character, as escapes in a TOML string can give,
    // is taken back to the character's start.)
    let mut o = offset.min(text.len());
    while !text.is_char_boundary(o) {
        o -= 1;
    }
    let before = &text[..o];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;
    use proptest::prelude::*;

    fn value(text: &str, names: &[&str], values: &[f64]) -> f64 {
        Formula::parse(text, names).unwrap().eval(values)
    }

    #[test]
    fn precedence_and_associativity_are_the_usual_ones() {
        assert_eq!(value("1 + 2*3^2", &[], &[]), 19.0);
        assert_eq!(value("-2^2", &[], &[]), -4.0);
        assert_eq!(value("2^3^2", &[], &[]), 512.0);
        assert_eq!(value("(1 + 2) * 3 - 4 / 2", &[], &[]), 7.0);
        assert_eq!(value("10 - 3 - 2", &[], &[]), 5.0);
        assert_eq!(value("2 * -3", &[], &[]), -6.0);
        assert_eq!(value("1.5e-3 * 2E2", &[], &[]), 0.3);
        assert!((value("atan2(1, 1) - pi/4", &[], &[])).abs() < 1e-16);
        assert_eq!(value("abs(-3) + sqrt(16) + exp(0) + ln(1)", &[], &[]), 8.0);
        assert_eq!(value("x*y - x^0.5", &["x", "y"], &[4.0, 3.0]), 10.0);
        assert_eq!(value("pow(x, y)", &["x", "y"], &[2.0, 10.0]), 1024.0);
    }

    /// Dual numbers flow through: the derivative of x³ + sin(x)·e^x + x^y
    /// at (0.7, 1.3) is 3x² + (cos x + sin x)e^x + y x^(y−1), exactly.
    #[test]
    fn derivatives_flow_through_the_formula() {
        let f = Formula::parse("x^3 + sin(x)*exp(x) + x^y - abs(-x)", &["x", "y"]).unwrap();
        let (x, y) = (0.7f64, 1.3f64);
        let d = f.eval(&[Dual64::new(x, 1.0), Dual64::new(y, 0.0)]);
        let want = 3.0 * x * x + (x.cos() + x.sin()) * x.exp() + y * x.powf(y - 1.0) - 1.0;
        assert!((d.eps - want).abs() < 1e-14, "{} against {want}", d.eps);
        assert_eq!(f.uses(), &[0, 1]);
    }

    /// Binding parameters folds constants and keeps the value.
    #[test]
    fn binding_fixes_slots_and_folds_constants() {
        let names = ["x", "a", "b", "X"];
        let text = "x*(1 - a)/2 + sin(b)^2*X + x^b + cos(a*b)";
        let f = Formula::parse(text, &names).unwrap();
        let (a, b) = (0.3, 2.0);
        let g = f.bind(1, &[a, b]);
        assert_eq!(g.uses(), &[0, 1]);
        for (x, xx) in [(0.7, -1.1), (-0.2, 0.4)] {
            let (u, v) = (f.eval(&[x, a, b, xx]), g.eval(&[x, xx]));
            assert!((u - v).abs() <= 1e-15 * u.abs(), "{u} {v}");
        }
        assert!(g.code.len() < f.code.len(), "{:?}", g.code);
        assert!(g.code.contains(&Op::PowI(2)), "{:?}", g.code);
        let k = Formula::parse("(1 - a)/2", &names)
            .unwrap()
            .bind(1, &[a, b]);
        assert_eq!(k.constant(), Some((1.0 - a) / 2.0));
    }

    #[test]
    fn errors_say_where_and_what_was_expected() {
        let err = |t: &str| Formula::parse(t, &["x", "theta"]).unwrap_err();
        let e = err("1 + ");
        assert_eq!(e.offset, 4);
        assert!(
            e.message.contains("expected a number, a name or '('"),
            "{e}"
        );
        let e = err("x +* 2");
        assert_eq!(e.offset, 3);
        let e = err("(1 + x");
        assert!(e.message.contains("expected ')'"), "{e}");
        // An unclosed '(' is pointed at, not the formula's end.
        let e = err("2*(1 + (x)");
        assert_eq!(e.offset, 2, "{e}");
        assert!(e.message.contains("this '(' is not closed"), "{e}");
        let e = err("x + sin((theta + x)");
        assert_eq!(e.offset, 7, "{e}");
        assert!(e.message.contains("the '(' of sin is not closed"), "{e}");
        let e = err("foo(1)");
        assert!(e.message.contains("'foo' is not a function"), "{e}");
        let e = err("2 * q");
        assert_eq!(e.offset, 4);
        assert!(
            e.message.contains("unknown name 'q'") && e.message.contains("x, theta"),
            "{e}"
        );
        let e = err("sin x");
        assert!(e.message.contains("'(' after the function sin"), "{e}");
        let e = err("atan2(1)");
        assert!(e.message.contains("atan2 takes 2 arguments, not 1"), "{e}");
        let e = err("1 2");
        assert!(e.message.contains("expected an operator or the end"), "{e}");
        let e = err("x # 2");
        assert!(e.message.contains("unexpected '#'"), "{e}");
        let deep = "(".repeat(200) + "1" + &")".repeat(200);
        assert!(err(&deep).message.contains("too deeply"));
        assert_eq!(line_col("a\nbc = 1 +", 9), (2, 8));
        assert_eq!(line_col("θ = 1", 1), (1, 1));
    }

    proptest! {
        /// Arbitrary text never panics: it parses and evaluates, or is an
        /// error with an offset inside the text.
        #[test]
        fn arbitrary_text_never_panics(text in "[-+*/^() ,.0-9a-z_eE]{0,40}") {
            match Formula::parse(&text, &["x", "y"]) {
                Ok(f) => { let _ = f.eval(&[0.3, -1.2]); }
                Err(e) => prop_assert!(e.offset <= text.len()),
            }
        }

        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..60)) {
            let text = String::from_utf8_lossy(&bytes);
            if let Ok(f) = Formula::parse(&text, &["x"]) {
                let _ = f.eval(&[1.0]);
            }
        }
    }
}
