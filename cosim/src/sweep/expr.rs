//! Derived values of a sweep: a small arithmetic expression over the swept values
//! (`"arm.m * arm.l^2"`), or a piecewise-linear table of one of them.
//!
//! Expressions: numbers, names (the axes' and earlier derived values' names, dots
//! allowed: `arm.m`), `+ - * / ^` (power, right-associative, above unary minus:
//! `-x^2` is `-(x^2)`), parentheses, the constant `pi` and the functions `sqrt exp ln
//! log10 sin cos tan abs` of one argument and `min max pow` of two.

/// What is wrong with an expression's text.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExprError {
    /// Digits that do not make a number (`1.2.3`).
    #[error("{0:?} is not a number")]
    NotANumber(String),
    /// A character no token starts with.
    #[error("unexpected character {character:?} at {column}")]
    UnexpectedCharacter {
        /// The character.
        character: char,
        /// Its column, from 1.
        column: usize,
    },
    /// A call of a function not in the list.
    #[error("unknown function {0:?} (known: {known})", known = function_names())]
    UnknownFunction(String),
    /// A call whose argument list is not closed.
    #[error("missing ')' after the arguments of {0}")]
    UnclosedCall(String),
    /// A call with the wrong number of arguments.
    #[error("{function} takes {arity} argument(s), got {got}")]
    Arity {
        /// The function.
        function: String,
        /// How many it takes.
        arity: usize,
        /// How many it was given.
        got: usize,
    },
    /// A parenthesis not closed.
    #[error("missing ')'")]
    UnclosedParenthesis,
    /// An operator where an operand belongs.
    #[error("unexpected {0:?}")]
    UnexpectedOperator(char),
    /// The text ends where an operand belongs.
    #[error("the expression ends too early")]
    EndsEarly,
    /// Text after a complete expression (the first token left, as lexed).
    #[error("unexpected {0} after the expression")]
    Trailing(String),
}

/// What is wrong with a table, or with where it is read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TableError {
    /// x and y of different lengths.
    #[error("x has {x} values and y {y}")]
    Lengths {
        /// Length of x.
        x: usize,
        /// Length of y.
        y: usize,
    },
    /// Fewer than two points.
    #[error("a table needs at least two points")]
    TooFewPoints,
    /// A NaN or infinite x or y.
    #[error("every x and y must be finite")]
    NotFinite,
    /// x not strictly increasing.
    #[error("x must be strictly increasing")]
    NotIncreasing,
    /// Read outside its x range (a table is not extrapolated).
    #[error("{x} is outside the table's x range [{lo}, {hi}]")]
    OutOfRange {
        /// Where it was read.
        x: f64,
        /// Its first x.
        lo: f64,
        /// Its last x.
        hi: f64,
    },
}

/// The functions an expression may call, for [`ExprError::UnknownFunction`].
fn function_names() -> String {
    FUNCTIONS.map(|(f, _)| f).join(", ")
}

/// A parsed expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A number.
    Num(f64),
    /// A swept or derived value by name.
    Var(String),
    /// −e.
    Neg(Box<Expr>),
    /// a op b, op one of `+ - * / ^`.
    Bin(char, Box<Expr>, Box<Expr>),
    /// f(args).
    Call(String, Vec<Expr>),
}

const FUNCTIONS: [(&str, usize); 11] = [
    ("sqrt", 1),
    ("exp", 1),
    ("ln", 1),
    ("log10", 1),
    ("sin", 1),
    ("cos", 1),
    ("tan", 1),
    ("abs", 1),
    ("min", 2),
    ("max", 2),
    ("pow", 2),
];

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Op(char),
}

fn lex(s: &str) -> Result<Vec<Tok>, ExprError> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i] as char;
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || (c == '.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    i = j;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text = &s[start..i];
            out.push(Tok::Num(
                text.parse()
                    .map_err(|_| ExprError::NotANumber(text.to_owned()))?,
            ));
        } else if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'.') {
                i += 1;
            }
            out.push(Tok::Name(s[start..i].to_owned()));
        } else if "+-*/^(),".contains(c) {
            out.push(Tok::Op(c));
            i += 1;
        } else {
            return Err(ExprError::UnexpectedCharacter {
                character: c,
                column: i + 1,
            });
        }
    }
    Ok(out)
}

struct Parser {
    toks: Vec<Tok>,
    pos: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos)
    }
    fn eat(&mut self, op: char) -> bool {
        if self.peek() == Some(&Tok::Op(op)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }
    // sum := product (('+' | '-') product)*
    fn sum(&mut self) -> Result<Expr, ExprError> {
        let mut e = self.product()?;
        loop {
            let op = match self.peek() {
                Some(Tok::Op(c @ ('+' | '-'))) => *c,
                _ => return Ok(e),
            };
            self.pos += 1;
            e = Expr::Bin(op, Box::new(e), Box::new(self.product()?));
        }
    }
    // product := unary (('*' | '/') unary)*
    fn product(&mut self) -> Result<Expr, ExprError> {
        let mut e = self.unary()?;
        loop {
            let op = match self.peek() {
                Some(Tok::Op(c @ ('*' | '/'))) => *c,
                _ => return Ok(e),
            };
            self.pos += 1;
            e = Expr::Bin(op, Box::new(e), Box::new(self.unary()?));
        }
    }
    // unary := '-' unary | power
    fn unary(&mut self) -> Result<Expr, ExprError> {
        if self.eat('-') {
            return Ok(Expr::Neg(Box::new(self.unary()?)));
        }
        if self.eat('+') {
            return self.unary();
        }
        self.power()
    }
    // power := atom ('^' unary)?
    fn power(&mut self) -> Result<Expr, ExprError> {
        let base = self.atom()?;
        if self.eat('^') {
            return Ok(Expr::Bin('^', Box::new(base), Box::new(self.unary()?)));
        }
        Ok(base)
    }
    fn atom(&mut self) -> Result<Expr, ExprError> {
        match self.toks.get(self.pos).cloned() {
            Some(Tok::Num(x)) => {
                self.pos += 1;
                Ok(Expr::Num(x))
            }
            Some(Tok::Name(n)) => {
                self.pos += 1;
                if self.eat('(') {
                    let Some(&(_, arity)) = FUNCTIONS.iter().find(|(f, _)| *f == n) else {
                        return Err(ExprError::UnknownFunction(n));
                    };
                    let mut args = vec![self.sum()?];
                    while self.eat(',') {
                        args.push(self.sum()?);
                    }
                    if !self.eat(')') {
                        return Err(ExprError::UnclosedCall(n));
                    }
                    if args.len() != arity {
                        return Err(ExprError::Arity {
                            function: n,
                            arity,
                            got: args.len(),
                        });
                    }
                    Ok(Expr::Call(n, args))
                } else if n == "pi" {
                    Ok(Expr::Num(std::f64::consts::PI))
                } else {
                    Ok(Expr::Var(n))
                }
            }
            Some(Tok::Op('(')) => {
                self.pos += 1;
                let e = self.sum()?;
                if !self.eat(')') {
                    return Err(ExprError::UnclosedParenthesis);
                }
                Ok(e)
            }
            Some(Tok::Op(c)) => Err(ExprError::UnexpectedOperator(c)),
            None => Err(ExprError::EndsEarly),
        }
    }
}

impl Expr {
    /// Parses `text`, or says what is wrong with it.
    pub fn parse(text: &str) -> Result<Self, ExprError> {
        let mut p = Parser {
            toks: lex(text)?,
            pos: 0,
        };
        let e = p.sum()?;
        if p.pos != p.toks.len() {
            return Err(ExprError::Trailing(format!("{:?}", p.toks[p.pos])));
        }
        Ok(e)
    }

    /// The names it reads.
    pub fn names(&self) -> Vec<&str> {
        match self {
            Self::Num(_) => vec![],
            Self::Var(n) => vec![n.as_str()],
            Self::Neg(e) => e.names(),
            Self::Bin(_, a, b) => [a.names(), b.names()].concat(),
            Self::Call(_, args) => args.iter().flat_map(Self::names).collect(),
        }
    }

    /// Its value, names looked up by `get` (every name was checked when the sweep was
    /// read, so a missing one is NaN).
    pub fn eval(&self, get: &dyn Fn(&str) -> Option<f64>) -> f64 {
        match self {
            Self::Num(x) => *x,
            Self::Var(n) => get(n).unwrap_or(f64::NAN),
            Self::Neg(e) => -e.eval(get),
            Self::Bin(op, a, b) => {
                let (a, b) = (a.eval(get), b.eval(get));
                match op {
                    '+' => a + b,
                    '-' => a - b,
                    '*' => a * b,
                    '/' => a / b,
                    _ => a.powf(b),
                }
            }
            Self::Call(f, args) => {
                let v: Vec<f64> = args.iter().map(|a| a.eval(get)).collect();
                match f.as_str() {
                    "sqrt" => v[0].sqrt(),
                    "exp" => v[0].exp(),
                    "ln" => v[0].ln(),
                    "log10" => v[0].log10(),
                    "sin" => v[0].sin(),
                    "cos" => v[0].cos(),
                    "tan" => v[0].tan(),
                    "abs" => v[0].abs(),
                    "min" => v[0].min(v[1]),
                    "max" => v[0].max(v[1]),
                    _ => v[0].powf(v[1]),
                }
            }
        }
    }
}

/// A piecewise-linear table y(x), x strictly increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

impl Table {
    /// Checks the table: at least two points, as many x as y, all finite, x increasing.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, TableError> {
        if x.len() != y.len() {
            return Err(TableError::Lengths {
                x: x.len(),
                y: y.len(),
            });
        }
        if x.len() < 2 {
            return Err(TableError::TooFewPoints);
        }
        if x.iter().chain(&y).any(|v| !v.is_finite()) {
            return Err(TableError::NotFinite);
        }
        if x.windows(2).any(|w| w[1] <= w[0]) {
            return Err(TableError::NotIncreasing);
        }
        Ok(Self { x, y })
    }

    /// y at `x` by linear interpolation; outside [x₀, xₙ] an error giving the range
    /// (a table is not extrapolated).
    pub fn at(&self, x: f64) -> Result<f64, TableError> {
        let (lo, hi) = (self.x[0], self.x[self.x.len() - 1]);
        if !(lo..=hi).contains(&x) {
            return Err(TableError::OutOfRange { x, lo, hi });
        }
        let i = self
            .x
            .partition_point(|&v| v <= x)
            .clamp(1, self.x.len() - 1);
        let (x0, x1, y0, y1) = (self.x[i - 1], self.x[i], self.y[i - 1], self.y[i]);
        Ok(y0 + (x - x0) / (x1 - x0) * (y1 - y0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(s: &str) -> f64 {
        Expr::parse(s).unwrap().eval(&|n| match n {
            "arm.m" => Some(2.0),
            "arm.l" => Some(0.5),
            _ => None,
        })
    }

    #[test]
    fn precedence_and_functions() {
        assert_eq!(eval("arm.m * arm.l^2"), 0.5);
        assert_eq!(eval("-2^2"), -4.0);
        assert_eq!(eval("2^3^2"), 512.0);
        assert_eq!(eval("(1 + 2) * 3 - 4 / 2"), 7.0);
        assert_eq!(eval("max(arm.m, 3) + sqrt(4) + 1e-1"), 5.1);
        assert_eq!(eval("pi"), std::f64::consts::PI);
        assert_eq!(
            Expr::parse("arm.m * arm.l + arm.m").unwrap().names(),
            ["arm.m", "arm.l", "arm.m"]
        );
    }

    #[test]
    fn bad_expressions_say_why() {
        for (s, want) in [
            ("1 +", "ends too early"),
            ("foo(1)", "unknown function \"foo\""),
            ("min(1)", "takes 2"),
            ("(1", "missing ')'"),
            ("1 2", "after the expression"),
            ("1 $ 2", "unexpected character '$' at 3"),
            ("1.2.3", "\"1.2.3\" is not a number"),
            ("sqrt(2", "missing ')' after the arguments of sqrt"),
            ("*2", "unexpected '*'"),
        ] {
            let e = Expr::parse(s).unwrap_err().to_string();
            assert!(e.contains(want), "{s}: {e}");
        }
    }

    #[test]
    fn tables_interpolate_and_refuse_to_extrapolate() {
        let t = Table::new(vec![0.0, 1.0, 3.0], vec![0.0, 10.0, 30.0]).unwrap();
        assert_eq!(t.at(0.5).unwrap(), 5.0);
        assert_eq!(t.at(3.0).unwrap(), 30.0);
        assert_eq!(t.at(2.0).unwrap(), 20.0);
        assert_eq!(
            t.at(3.5).unwrap_err().to_string(),
            "3.5 is outside the table's x range [0, 3]"
        );
        assert_eq!(
            Table::new(vec![1.0, 1.0], vec![0.0, 1.0]),
            Err(TableError::NotIncreasing)
        );
    }
}
