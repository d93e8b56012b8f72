//! Expression parser: a hand-written lexer and precedence-climbing parser.

use super::{BinaryOp, Builtin, Expr, ExprError, MAX_DEPTH, Scan, UnaryOp, scan_number};

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Ident(String),
    /// `v(...)` or `i(...)` already split into its names.
    Probe(char, Vec<String>),
    Op(&'static str),
    LParen,
    RParen,
    Comma,
    Question,
    Colon,
    End,
}

struct Lexer<'a> {
    s: &'a str,
    b: &'a [u8],
    pos: usize,
}

fn err(offset: usize, message: impl Into<String>) -> ExprError {
    ExprError {
        offset,
        message: message.into(),
    }
}

impl<'a> Lexer<'a> {
    fn skip_ws(&mut self) {
        while self.pos < self.b.len() && (self.b[self.pos] as char).is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    /// The next token and its starting offset.
    fn next(&mut self) -> Result<(Tok, usize), ExprError> {
        self.skip_ws();
        let start = self.pos;
        let b = self.b;
        if start >= b.len() {
            return Ok((Tok::End, start));
        }
        let c = b[start];
        let two = |x: u8| b.get(start + 1) == Some(&x);
        let (tok, len) = match c {
            b'0'..=b'9' | b'.' => match scan_number(&b[start..]) {
                Scan::Number(v, n) => (Tok::Num(v), n),
                Scan::Malformed(_) => return Err(err(start, "malformed number")),
                Scan::NotANumber => return Err(err(start, "unexpected '.'")),
            },
            b'a'..=b'z' | b'A'..=b'Z' | b'_' => {
                let mut end = start + 1;
                while end < b.len()
                    && (b[end].is_ascii_alphanumeric() || b[end] == b'_' || b[end] == b'.')
                {
                    end += 1;
                }
                let name = self.s[start..end].to_ascii_lowercase();
                // `v(` / `i(`: node and source names are read raw up to `)`.
                let mut k = end;
                while k < b.len() && (b[k] as char).is_ascii_whitespace() {
                    k += 1;
                }
                if (name == "v" || name == "i") && b.get(k) == Some(&b'(') {
                    let open = k;
                    let Some(close) = self.s[open..].find(')').map(|p| p + open) else {
                        return Err(err(open, "missing ')'"));
                    };
                    let inner = &self.s[open + 1..close];
                    let mut names = Vec::new();
                    for part in inner.split(',') {
                        let p = part.trim();
                        if p.is_empty()
                            || p.chars()
                                .any(|ch| ch.is_whitespace() || "(){}=".contains(ch))
                        {
                            return Err(err(open + 1, format!("bad name in {name}(...)")));
                        }
                        names.push(p.to_lowercase());
                    }
                    let max = if name == "v" { 2 } else { 1 };
                    if names.len() > max {
                        return Err(err(
                            open + 1,
                            format!("{name}(...) takes at most {max} name(s)"),
                        ));
                    }
                    let ch = if name == "v" { 'v' } else { 'i' };
                    (Tok::Probe(ch, names), close + 1 - start)
                } else {
                    (Tok::Ident(name), end - start)
                }
            }
            b'(' | b'{' => (Tok::LParen, 1),
            b')' | b'}' => (Tok::RParen, 1),
            b',' => (Tok::Comma, 1),
            b'?' => (Tok::Question, 1),
            b':' => (Tok::Colon, 1),
            b'+' => (Tok::Op("+"), 1),
            b'-' => (Tok::Op("-"), 1),
            b'*' if two(b'*') => (Tok::Op("^"), 2),
            b'*' => (Tok::Op("*"), 1),
            b'/' => (Tok::Op("/"), 1),
            b'^' => (Tok::Op("^"), 1),
            b'<' if two(b'=') => (Tok::Op("<="), 2),
            b'<' => (Tok::Op("<"), 1),
            b'>' if two(b'=') => (Tok::Op(">="), 2),
            b'>' => (Tok::Op(">"), 1),
            b'=' if two(b'=') => (Tok::Op("=="), 2),
            b'!' if two(b'=') => (Tok::Op("!="), 2),
            b'!' => (Tok::Op("!"), 1),
            b'&' if two(b'&') => (Tok::Op("&&"), 2),
            b'|' if two(b'|') => (Tok::Op("||"), 2),
            // LTspice's and PSpice's Boolean operators (true above 0.5).
            b'&' => (Tok::Op("&"), 1),
            b'|' => (Tok::Op("|"), 1),
            b'~' => (Tok::Op("~"), 1),
            _ => {
                let ch = self.s[start..].chars().next().unwrap_or('?');
                return Err(err(start, format!("unexpected character '{ch}'")));
            }
        };
        self.pos = start + len;
        Ok((tok, start))
    }
}

struct Parser<'a> {
    lex: Lexer<'a>,
    tok: Tok,
    at: usize,
    depth: usize,
    user_funcs: &'a dyn Fn(&str) -> Option<usize>,
}

/// Parses an expression using only the built-in functions.
///
/// ```
/// use resona::expr::{parse_expr, EmptyEnv};
/// let e = parse_expr("-2^2 + 1k/2").unwrap();
/// assert_eq!(e.eval(&EmptyEnv).unwrap(), 496.0);
/// ```
pub fn parse_expr(text: &str) -> Result<Expr, ExprError> {
    parse_expr_with(text, &|_| None)
}

/// Parses an expression; `user_funcs(name)` gives the arity of user functions (`.func`)
/// that may be called besides the built-ins. Built-in names take precedence.
pub fn parse_expr_with(
    text: &str,
    user_funcs: &dyn Fn(&str) -> Option<usize>,
) -> Result<Expr, ExprError> {
    let mut lex = Lexer {
        s: text,
        b: text.as_bytes(),
        pos: 0,
    };
    let (tok, at) = lex.next()?;
    let mut p = Parser {
        lex,
        tok,
        at,
        depth: 0,
        user_funcs,
    };
    if p.tok == Tok::End {
        return Err(err(0, "empty expression"));
    }
    let (e, _) = p.ternary()?;
    if p.tok != Tok::End {
        return Err(err(p.at, format!("unexpected {}", describe(&p.tok))));
    }
    Ok(e)
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(v) => format!("number {v}"),
        Tok::Ident(n) => format!("'{n}'"),
        Tok::Probe(c, _) => format!("'{c}(...)'"),
        Tok::Op(o) => format!("'{o}'"),
        Tok::LParen => "'('".into(),
        Tok::RParen => "')'".into(),
        Tok::Comma => "','".into(),
        Tok::Question => "'?'".into(),
        Tok::Colon => "':'".into(),
        Tok::End => "end of expression".into(),
    }
}

/// `e > 0.5`: the truth of an operand of LTspice's `~ & |`.
fn truth(e: Expr) -> Expr {
    Expr::Binary(BinaryOp::Gt, Box::new(e), Box::new(Expr::Number(0.5)))
}

/// Deepest nesting of parentheses, calls and unary operators the parser recurses into.
const MAX_NEST: usize = 100;

/// Tree height of a parsed subexpression.
type Parsed = (Expr, usize);

impl Parser<'_> {
    fn bump(&mut self) -> Result<(), ExprError> {
        let (t, at) = self.lex.next()?;
        self.tok = t;
        self.at = at;
        Ok(())
    }

    /// Bounds the parser's recursion.
    fn enter(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_NEST {
            return Err(err(self.at, "expression nested too deeply"));
        }
        Ok(())
    }

    /// Bounds the height of the tree being built.
    fn node(&self, e: Expr, h: usize) -> Result<Parsed, ExprError> {
        if h > MAX_DEPTH / 2 {
            return Err(err(self.at, "expression nested too deeply"));
        }
        Ok((e, h))
    }

    fn is_op(&self, o: &str) -> bool {
        matches!(&self.tok, Tok::Op(x) if *x == o)
    }

    fn ternary(&mut self) -> Result<Parsed, ExprError> {
        self.enter()?;
        let (c, hc) = self.binary(0)?;
        let r = if self.tok == Tok::Question {
            self.bump()?;
            let (a, ha) = self.ternary()?;
            if self.tok != Tok::Colon {
                return Err(err(
                    self.at,
                    format!("expected ':', found {}", describe(&self.tok)),
                ));
            }
            self.bump()?;
            let (b, hb) = self.ternary()?;
            let h = 1 + hc.max(ha).max(hb);
            self.node(Expr::Ternary(Box::new(c), Box::new(a), Box::new(b)), h)?
        } else {
            (c, hc)
        };
        self.depth -= 1;
        Ok(r)
    }

    /// Binary operators by precedence level: 0 `|| |`, 1 `&& &`, 2 `== !=`, 3 `< <= > >=`,
    /// 4 `+ -`, 5 `* /`. Left-associative. `&` and `|` (LTspice, PSpice) take an operand
    /// as true when it is above 0.5; `&&` and `||` (ngspice) when it is not 0.
    fn binary(&mut self, level: usize) -> Result<Parsed, ExprError> {
        const LEVELS: [&[(&str, BinaryOp)]; 6] = [
            &[("||", BinaryOp::Or), ("|", BinaryOp::Or)],
            &[("&&", BinaryOp::And), ("&", BinaryOp::And)],
            &[("==", BinaryOp::Eq), ("!=", BinaryOp::Ne)],
            &[
                ("<", BinaryOp::Lt),
                ("<=", BinaryOp::Le),
                (">", BinaryOp::Gt),
                (">=", BinaryOp::Ge),
            ],
            &[("+", BinaryOp::Add), ("-", BinaryOp::Sub)],
            &[("*", BinaryOp::Mul), ("/", BinaryOp::Div)],
        ];
        if level == LEVELS.len() {
            return self.unary();
        }
        let (mut lhs, mut h) = self.binary(level + 1)?;
        while let Some((sym, op)) = LEVELS[level].iter().find(|(s, _)| self.is_op(s)).copied() {
            self.bump()?;
            let (mut rhs, mut hr) = self.binary(level + 1)?;
            if sym == "&" || sym == "|" {
                (lhs, h) = (truth(lhs), h + 1);
                (rhs, hr) = (truth(rhs), hr + 1);
            }
            let hn = 1 + h.max(hr);
            (lhs, h) = self.node(Expr::Binary(op, Box::new(lhs), Box::new(rhs)), hn)?;
        }
        Ok((lhs, h))
    }

    fn unary(&mut self) -> Result<Parsed, ExprError> {
        let op = if self.is_op("-") {
            Some(UnaryOp::Neg)
        } else if self.is_op("+") {
            Some(UnaryOp::Plus)
        } else if self.is_op("!") || self.is_op("~") {
            Some(UnaryOp::Not)
        } else {
            None
        };
        match op {
            Some(op) => {
                let boolean = self.is_op("~");
                self.enter()?;
                self.bump()?;
                let (mut a, mut h) = self.unary()?;
                if boolean {
                    (a, h) = (truth(a), h + 1);
                }
                self.depth -= 1;
                self.node(Expr::Unary(op, Box::new(a)), h + 1)
            }
            None => self.power(),
        }
    }

    /// `primary (^ unary)?`, right-associative through the unary operand.
    fn power(&mut self) -> Result<Parsed, ExprError> {
        let (base, hb) = self.primary()?;
        if self.is_op("^") {
            self.enter()?;
            self.bump()?;
            let (exp, he) = self.unary()?;
            self.depth -= 1;
            let h = 1 + hb.max(he);
            return self.node(
                Expr::Binary(BinaryOp::Pow, Box::new(base), Box::new(exp)),
                h,
            );
        }
        Ok((base, hb))
    }

    fn primary(&mut self) -> Result<Parsed, ExprError> {
        let at = self.at;
        match std::mem::replace(&mut self.tok, Tok::End) {
            Tok::Num(v) => {
                self.bump()?;
                Ok((Expr::Number(v), 1))
            }
            Tok::Probe(c, names) => {
                self.bump()?;
                let mut it = names.into_iter();
                let Some(a) = it.next() else {
                    return Err(err(at, format!("{c}() needs a name")));
                };
                let e = if c == 'v' {
                    Expr::Voltage(a, it.next())
                } else {
                    Expr::Current(a)
                };
                Ok((e, 1))
            }
            Tok::Ident(name) => {
                self.bump()?;
                if self.tok != Tok::LParen {
                    return Ok((Expr::Ident(name), 1));
                }
                let arity: (usize, usize) = match Builtin::from_name(&name) {
                    Some(b) => b.arity(),
                    None => match (self.user_funcs)(&name) {
                        Some(n) => (n, n),
                        None => return Err(err(at, format!("unknown function '{name}'"))),
                    },
                };
                self.enter()?;
                self.bump()?;
                let mut args = Vec::new();
                let mut h = 0;
                if self.tok != Tok::RParen {
                    loop {
                        let (a, ha) = self.ternary()?;
                        args.push(a);
                        h = h.max(ha);
                        if self.tok == Tok::Comma {
                            self.bump()?;
                            continue;
                        }
                        break;
                    }
                }
                if self.tok != Tok::RParen {
                    return Err(err(
                        self.at,
                        format!("expected ',' or ')', found {}", describe(&self.tok)),
                    ));
                }
                self.bump()?;
                self.depth -= 1;
                let counted = match Builtin::from_name(&name) {
                    Some(b) => b.check_count(args.len()),
                    None if args.len() != arity.0 => {
                        Err(format!("takes {} argument(s), got {}", arity.0, args.len()))
                    }
                    None => Ok(()),
                };
                if let Err(e) = counted {
                    return Err(err(at, format!("function '{name}' {e}")));
                }
                self.node(Expr::Call(name, args), h + 1)
            }
            Tok::LParen => {
                self.enter()?;
                self.bump()?;
                let e = self.ternary()?;
                if self.tok != Tok::RParen {
                    return Err(err(
                        self.at,
                        format!("expected ')', found {}", describe(&self.tok)),
                    ));
                }
                self.bump()?;
                self.depth -= 1;
                Ok(e)
            }
            other => Err(err(at, format!("unexpected {}", describe(&other)))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::EmptyEnv;

    fn ev(s: &str) -> f64 {
        parse_expr(s).unwrap().eval(&EmptyEnv).unwrap()
    }

    /// LTspice's Boolean `~ & |` take an operand as true above 0.5 (ngspice's `! && ||`
    /// above 0); they bind as `!`, `&&` and `||`; arithmetic binds tighter.
    #[test]
    fn boolean_operators() {
        assert_eq!(ev("0.7 & 0.6"), 1.0);
        assert_eq!(ev("0.3 & 1"), 0.0);
        assert_eq!(ev("0.3 && 1"), 1.0);
        assert_eq!(ev("0.3 | 0.4"), 0.0);
        assert_eq!(ev("0.3 | 0.6"), 1.0);
        assert_eq!(ev("~0.3"), 1.0);
        assert_eq!(ev("~0.6"), 0.0);
        assert_eq!(ev("1 | 0 & 0"), 1.0);
        assert_eq!(ev("0.2*3 & 1"), 1.0);
        assert_eq!(ev("2*3"), 6.0);
    }

    /// The micro sign (U+00B5) and the Greek mu (U+03BC) are the prefix u.
    #[test]
    fn micro_sign() {
        assert_eq!(ev("1µ"), 1e-6);
        assert_eq!(ev("4.7μF"), 4.7e-6);
    }

    /// Operator precedence and associativity, including ngspice's `-2^2 = -4`.
    #[test]
    fn precedence() {
        assert_eq!(ev("1+2*3"), 7.0);
        assert_eq!(ev("(1+2)*3"), 9.0);
        assert_eq!(ev("-2^2"), -4.0);
        assert_eq!(ev("2^3^2"), 512.0);
        assert_eq!(ev("2**3"), 8.0);
        assert_eq!(ev("2^-1"), 0.5);
        assert_eq!(ev("8/2/2"), 2.0);
        assert_eq!(ev("1-2-3"), -4.0);
        assert_eq!(ev("1 < 2 == 1"), 1.0);
        assert_eq!(ev("1 || 0 && 0"), 1.0);
        assert_eq!(ev("0 ? 1 : 2 ? 3 : 4"), 3.0);
        assert_eq!(ev("{2k}*2"), 4000.0);
        assert_eq!(ev("!0 + !5"), 1.0);
    }

    /// Errors carry the byte offset of the offending text.
    #[test]
    fn error_offsets() {
        let e = parse_expr("1 + foo(2)").unwrap_err();
        assert_eq!(e.offset, 4);
        assert!(e.message.contains("unknown function 'foo'"));
        assert_eq!(parse_expr("1 +").unwrap_err().offset, 3);
        assert_eq!(parse_expr("(1").unwrap_err().offset, 2);
        assert_eq!(parse_expr("2e").unwrap_err().offset, 0);
        assert!(
            parse_expr("atan2(1)")
                .unwrap_err()
                .message
                .contains("takes 2")
        );
    }

    /// Deep nesting fails cleanly instead of overflowing the stack.
    #[test]
    fn depth_limit() {
        let s = "(".repeat(100_000) + "1" + &")".repeat(100_000);
        assert!(parse_expr(&s).is_err());
        let s = vec!["1"; 100_000].join("+");
        assert!(parse_expr(&s).is_err());
        let s = "-".repeat(100_000) + "1";
        assert!(parse_expr(&s).is_err());
    }
}
