//! RS274NGC expressions as LinuxCNC reads and evaluates them
//! (`docs/programs.md`, Import: "expressions `[…]` with every operator and
//! function of the LinuxCNC manual").
//!
//! A value in a word is a number, `[expression]`, a parameter `#…`, a unary
//! function `SIN[…]`, `ATAN[y]/[x]`, `EXISTS[#<name>]`, or `+`/`-` before
//! any of these. Binary operators bind, tightest first: `**`; `*` `/` `MOD`;
//! `+` `-`; `EQ` `NE` `GT` `GE` `LT` `LE`; `AND` `OR` `XOR`; all of them
//! left to right, as LinuxCNC's operator stack does (`2 ** 3 ** 2` is 64).
//! Angles are degrees. The rules that decide numbers follow LinuxCNC:
//! `EQ`/`NE` compare within 0.0001, `MOD` is never negative, `ROUND` rounds
//! half away from zero, `FIX`/`FUP` are floor and ceiling; dividing by zero,
//! a negative number to a fractional power, `SQRT`/`LN`/`ACOS`/`ASIN` outside
//! their domain are errors. Other arithmetic is IEEE's (an overflow is an
//! infinity); the interpreter refuses a word whose value is not finite.
//!
//! The reader takes bytes with blanks allowed anywhere (LinuxCNC drops them
//! before it reads a line) and any case.

/// LinuxCNC's `TOLERANCE_EQUAL`: how close two values are to be `EQ`.
pub const TOLERANCE_EQUAL: f64 = 0.0001;

/// A binary operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    Power,
    Times,
    Divide,
    Modulo,
    Plus,
    Minus,
    Eq,
    Ne,
    Gt,
    Ge,
    Lt,
    Le,
    And,
    Or,
    Xor,
}

impl Op {
    /// Binding strength (LinuxCNC's `precedence`): larger binds tighter.
    fn precedence(self) -> u8 {
        match self {
            Op::Power => 6,
            Op::Times | Op::Divide | Op::Modulo => 5,
            Op::Plus | Op::Minus => 4,
            Op::Eq | Op::Ne | Op::Gt | Op::Ge | Op::Lt | Op::Le => 3,
            Op::And | Op::Or | Op::Xor => 2,
        }
    }

    const SPELLINGS: [(&'static str, Op); 15] = [
        ("**", Op::Power),
        ("*", Op::Times),
        ("/", Op::Divide),
        ("MOD", Op::Modulo),
        ("+", Op::Plus),
        ("-", Op::Minus),
        ("EQ", Op::Eq),
        ("NE", Op::Ne),
        ("GT", Op::Gt),
        ("GE", Op::Ge),
        ("LT", Op::Lt),
        ("LE", Op::Le),
        ("AND", Op::And),
        ("OR", Op::Or),
        ("XOR", Op::Xor),
    ];
}

/// A unary function `NAME[…]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    Abs,
    Acos,
    Asin,
    Cos,
    Exp,
    Fix,
    Fup,
    Ln,
    Round,
    Sin,
    Sqrt,
    Tan,
}

impl Func {
    const NAMES: [(&'static str, Func); 12] = [
        ("ABS", Func::Abs),
        ("ACOS", Func::Acos),
        ("ASIN", Func::Asin),
        ("COS", Func::Cos),
        ("EXP", Func::Exp),
        ("FIX", Func::Fix),
        ("FUP", Func::Fup),
        ("LN", Func::Ln),
        ("ROUND", Func::Round),
        ("SIN", Func::Sin),
        ("SQRT", Func::Sqrt),
        ("TAN", Func::Tan),
    ];
}

/// An expression tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    Num(f64),
    /// `#n`, `#[…]`, `##n`: a numbered parameter.
    Numbered(Box<Expr>),
    /// `#<name>`: lower case, blanks removed (LinuxCNC's spelling rule).
    Named(String),
    Neg(Box<Expr>),
    Unary(Func, Box<Expr>),
    /// `ATAN[y]/[x]`.
    Atan(Box<Expr>, Box<Expr>),
    /// `EXISTS[#<name>]`.
    Exists(String),
    Binary(Op, Box<Expr>, Box<Expr>),
}

/// Where the values of parameters come from.
pub trait Params {
    fn numbered(&self, index: f64) -> Result<f64, String>;
    fn named(&self, name: &str) -> Result<f64, String>;
    fn exists(&self, name: &str) -> bool;
}

impl Expr {
    /// The value under `params`; an error says why there is none.
    pub fn eval(&self, params: &dyn Params) -> Result<f64, String> {
        Ok(match self {
            Expr::Num(v) => *v,
            Expr::Numbered(index) => params.numbered(index.eval(params)?)?,
            Expr::Named(name) => params.named(name)?,
            Expr::Neg(e) => -e.eval(params)?,
            Expr::Unary(f, e) => unary(*f, e.eval(params)?)?,
            Expr::Atan(y, x) => y.eval(params)?.atan2(x.eval(params)?).to_degrees(),
            Expr::Exists(name) => f64::from(u8::from(params.exists(name))),
            Expr::Binary(op, a, b) => binary(*op, a.eval(params)?, b.eval(params)?)?,
        })
    }
}

/// A unary function's value, or why it has none.
pub fn unary(f: Func, x: f64) -> Result<f64, String> {
    let domain = |ok: bool, what: &str| {
        if ok {
            Ok(())
        } else {
            Err(format!("{what} of {x} is undefined"))
        }
    };
    Ok(match f {
        Func::Abs => x.abs(),
        // LinuxCNC's domain tests, as it writes them (a NaN passes them).
        Func::Acos => {
            domain(x.is_nan() || (-1.0..=1.0).contains(&x), "ACOS")?;
            x.acos().to_degrees()
        }
        Func::Asin => {
            domain(x.is_nan() || (-1.0..=1.0).contains(&x), "ASIN")?;
            x.asin().to_degrees()
        }
        Func::Cos => x.to_radians().cos(),
        Func::Exp => x.exp(),
        Func::Fix => x.floor(),
        Func::Fup => x.ceil(),
        Func::Ln => {
            domain(x.is_nan() || x > 0.0, "LN")?;
            x.ln()
        }
        Func::Round => (x + if x < 0.0 { -0.5 } else { 0.5 }).trunc(),
        Func::Sin => x.to_radians().sin(),
        Func::Sqrt => {
            domain(x.is_nan() || x >= 0.0, "SQRT")?;
            x.sqrt()
        }
        Func::Tan => x.to_radians().tan(),
    })
}

/// A binary operator's value, or why it has none.
pub fn binary(op: Op, a: f64, b: f64) -> Result<f64, String> {
    let truth = |t: bool| f64::from(u8::from(t));
    Ok(match op {
        Op::Power => {
            if a < 0.0 && b.is_finite() && b.floor() != b {
                return Err(format!(
                    "{a} ** {b}: a negative number to a fractional power"
                ));
            }
            a.powf(b)
        }
        Op::Times => a * b,
        Op::Divide => {
            if b == 0.0 {
                return Err(format!("{a} / 0: division by zero"));
            }
            a / b
        }
        Op::Modulo => {
            if b == 0.0 {
                return Err(format!("{a} MOD 0: division by zero"));
            }
            let m = a % b;
            if m < 0.0 { m + b.abs() } else { m }
        }
        Op::Plus => a + b,
        Op::Minus => a - b,
        Op::Eq => truth((a - b).abs() < TOLERANCE_EQUAL),
        Op::Ne => truth((a - b).abs() >= TOLERANCE_EQUAL),
        Op::Gt => truth(a > b),
        Op::Ge => truth(a >= b),
        Op::Lt => truth(a < b),
        Op::Le => truth(a <= b),
        Op::And => truth(a != 0.0 && b != 0.0),
        Op::Or => truth(a != 0.0 || b != 0.0),
        Op::Xor => truth((a != 0.0) != (b != 0.0)),
    })
}

/// A reading error: the byte offset where it was found, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadError {
    pub offset: usize,
    pub message: String,
}

/// Deeper nesting is no program anyone writes; the limit keeps the
/// recursive reader's stack small whatever the input.
const MAX_DEPTH: usize = 100;

/// Reads expressions from a line's bytes; `at` is the byte offset reached.
pub struct Reader<'a> {
    text: &'a [u8],
    pub at: usize,
    depth: usize,
}

impl<'a> Reader<'a> {
    pub fn new(text: &'a [u8], at: usize) -> Reader<'a> {
        Reader { text, at, depth: 0 }
    }

    fn skip_blanks(&mut self) {
        while matches!(self.text.get(self.at), Some(b' ' | b'\t' | b'\r')) {
            self.at += 1;
        }
    }

    /// The next non-blank byte, upper case, without taking it.
    pub fn peek(&mut self) -> Option<u8> {
        self.skip_blanks();
        self.text.get(self.at).map(u8::to_ascii_uppercase)
    }

    fn fail<T>(&self, message: impl Into<String>) -> Result<T, ReadError> {
        Err(ReadError {
            offset: self.at.min(self.text.len()),
            message: message.into(),
        })
    }

    fn expect(&mut self, c: u8, what: &str) -> Result<(), ReadError> {
        if self.peek() == Some(c) {
            self.at += 1;
            Ok(())
        } else {
            self.fail(format!("expected '{}' {what}", c as char))
        }
    }

    /// Takes `word` (letters, case-insensitive, blanks allowed between
    /// them) if it comes next.
    fn take_word(&mut self, word: &str) -> bool {
        let start = self.at;
        for w in word.bytes() {
            if self.peek() != Some(w) {
                self.at = start;
                return false;
            }
            self.at += 1;
        }
        true
    }

    /// A value: what may follow a word's letter.
    pub fn value(&mut self) -> Result<Expr, ReadError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return self.fail(format!("expression nested deeper than {MAX_DEPTH} levels"));
        }
        let v = self.value_inner();
        self.depth -= 1;
        v
    }

    fn value_inner(&mut self) -> Result<Expr, ReadError> {
        match self.peek() {
            Some(b'[') => {
                self.at += 1;
                let e = self.expression()?;
                self.expect(b']', "to close the expression")?;
                Ok(e)
            }
            Some(b'#') => {
                self.at += 1;
                self.parameter()
            }
            Some(c @ (b'+' | b'-')) => {
                let start = self.at;
                self.at += 1;
                match self.peek() {
                    Some(d) if d.is_ascii_digit() || d == b'.' => {
                        self.at = start;
                        self.number()
                    }
                    _ => {
                        let v = self.value()?;
                        Ok(if c == b'-' { Expr::Neg(Box::new(v)) } else { v })
                    }
                }
            }
            Some(c) if c.is_ascii_alphabetic() => self.function(),
            _ => self.number(),
        }
    }

    /// After `#`: `<name>` or a value giving the number.
    pub fn parameter(&mut self) -> Result<Expr, ReadError> {
        if self.peek() == Some(b'<') {
            return Ok(Expr::Named(self.name()?));
        }
        Ok(Expr::Numbered(Box::new(self.value()?)))
    }

    /// `<name>` (the `<` next): lower case, blanks dropped.
    pub fn name(&mut self) -> Result<String, ReadError> {
        self.expect(b'<', "to open a name")?;
        let start = self.at;
        let mut name = String::new();
        loop {
            match self.text.get(self.at) {
                Some(b'>') => break,
                Some(b' ' | b'\t' | b'\r') => {}
                Some(c) if c.is_ascii_graphic() && !b"<[]()#;".contains(c) => {
                    name.push(c.to_ascii_lowercase() as char);
                }
                Some(_) => return self.fail("a name holds letters, digits and _ only"),
                None => {
                    self.at = start;
                    return self.fail("a name opened here is not closed with '>'");
                }
            }
            self.at += 1;
        }
        self.at += 1;
        if name.is_empty() {
            return self.fail("a name between '<' and '>' is empty");
        }
        Ok(name)
    }

    fn function(&mut self) -> Result<Expr, ReadError> {
        let start = self.at;
        if self.take_word("ATAN") {
            let y = self.bracketed("ATAN")?;
            self.expect(b'/', "after ATAN[y]: ATAN[y]/[x]")?;
            let x = self.bracketed("ATAN[y]/")?;
            return Ok(Expr::Atan(Box::new(y), Box::new(x)));
        }
        if self.take_word("EXISTS") {
            self.expect(b'[', "after EXISTS")?;
            self.expect(b'#', "in EXISTS[#<name>]")?;
            let name = self.name()?;
            self.expect(b']', "to close EXISTS[#<name>]")?;
            return Ok(Expr::Exists(name));
        }
        for (name, f) in Func::NAMES {
            if self.take_word(name) && self.peek() == Some(b'[') {
                return Ok(Expr::Unary(f, Box::new(self.bracketed(name)?)));
            }
            self.at = start;
        }
        self.fail(
            "expected a number, '[', '#' or a function (ABS ACOS ASIN ATAN COS EXISTS EXP \
             FIX FUP LN ROUND SIN SQRT TAN)",
        )
    }

    fn bracketed(&mut self, what: &str) -> Result<Expr, ReadError> {
        self.expect(b'[', &format!("after {what}"))?;
        let e = self.expression()?;
        self.expect(b']', &format!("to close {what}[…]"))?;
        Ok(e)
    }

    /// A number: sign, digits with at most one `.` (blanks between them).
    pub fn number(&mut self) -> Result<Expr, ReadError> {
        self.skip_blanks();
        let start = self.at;
        let mut text = String::new();
        if let Some(c @ (b'+' | b'-')) = self.text.get(self.at) {
            text.push(*c as char);
            self.at += 1;
        }
        loop {
            self.skip_blanks();
            match self.text.get(self.at) {
                Some(c) if c.is_ascii_digit() || *c == b'.' => {
                    text.push(*c as char);
                    self.at += 1;
                }
                _ => break,
            }
        }
        let body = text.trim_start_matches(['+', '-']);
        let ok = body.matches('.').count() <= 1 && body.bytes().any(|c| c.is_ascii_digit());
        match text.parse::<f64>() {
            Ok(v) if ok && v.is_finite() => Ok(Expr::Num(v)),
            _ => {
                self.at = start;
                self.fail("expected a number (digits with at most one '.')")
            }
        }
    }

    /// An expression inside brackets: values joined by binary operators.
    pub fn expression(&mut self) -> Result<Expr, ReadError> {
        self.climb(0)
    }

    fn climb(&mut self, min: u8) -> Result<Expr, ReadError> {
        let mut left = self.value()?;
        while let Some(op) = self.peek_op().filter(|(op, _)| op.precedence() > min) {
            self.at += op.1;
            let right = self.climb(op.0.precedence())?;
            left = Expr::Binary(op.0, Box::new(left), Box::new(right));
        }
        Ok(left)
    }

    /// The binary operator that comes next and its length in bytes.
    fn peek_op(&mut self) -> Option<(Op, usize)> {
        self.peek()?;
        let rest = &self.text[self.at..];
        Op::SPELLINGS.iter().find_map(|(s, op)| {
            let n = s.len();
            (rest.len() >= n && rest[..n].eq_ignore_ascii_case(s.as_bytes())).then_some((*op, n))
        })
    }
}

/// Reads one whole expression from `text` (tests and tools: the text must
/// be a value with nothing after it).
pub fn read(text: &str) -> Result<Expr, ReadError> {
    let mut r = Reader::new(text.as_bytes(), 0);
    let e = r.value()?;
    if r.peek().is_some() {
        return r.fail("unexpected text after the expression");
    }
    Ok(e)
}
