//! Comma-separated number lists, parsed straight from the file's bytes.
//!
//! Course files write `%f`-style numbers (`-0.500000`); those take a fast path
//! that is still correctly rounded: when the digits form an integer `m ≤ 2²⁴`
//! with at most 10 decimals, `m` and `10^k` are both exact in `f32`, so one
//! IEEE division gives the correctly rounded result. Anything else (more
//! digits, exponents) goes to the standard library's parser, which is exact.

/// What was wrong with one token of a list.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum NumberProblem {
    /// Not a number of the expected kind.
    Malformed,
    /// A float that is NaN or infinite.
    NotFinite,
}

/// A bad token: where it starts in the list's text, its position in the list,
/// and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct NumberError {
    pub offset: usize,
    pub index: usize,
    pub text: String,
    pub problem: NumberProblem,
}

const POW10: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

/// Parses one float token (already trimmed).
#[inline]
pub(crate) fn parse_f32(token: &[u8]) -> Result<f32, NumberProblem> {
    let (negative, digits) = match token.first() {
        Some(b'-') => (true, &token[1..]),
        Some(b'+') => (false, &token[1..]),
        _ => (false, token),
    };
    let mut mantissa: u64 = 0;
    let mut i = 0;
    let mut significant = 0;
    while i < digits.len() && digits[i].is_ascii_digit() && significant < 19 {
        mantissa = mantissa * 10 + u64::from(digits[i] - b'0');
        i += 1;
        significant += 1;
    }
    let mut decimals = 0;
    if i < digits.len() && digits[i] == b'.' {
        i += 1;
        while i < digits.len() && digits[i].is_ascii_digit() && significant < 19 {
            mantissa = mantissa * 10 + u64::from(digits[i] - b'0');
            i += 1;
            significant += 1;
            decimals += 1;
        }
    }
    if i == digits.len() && significant > 0 && mantissa <= 1 << 24 && decimals < POW10.len() {
        let v = mantissa as f32 / POW10[decimals];
        return Ok(if negative { -v } else { v });
    }
    let v: f32 = std::str::from_utf8(token)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or(NumberProblem::Malformed)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(NumberProblem::NotFinite)
    }
}

/// Parses one unsigned integer token (already trimmed).
#[inline]
pub(crate) fn parse_u32(token: &[u8]) -> Result<u32, NumberProblem> {
    let digits = token.strip_prefix(b"+").unwrap_or(token);
    if digits.is_empty() || digits.len() > 10 {
        return Err(NumberProblem::Malformed);
    }
    let mut v: u64 = 0;
    for &b in digits {
        if !b.is_ascii_digit() {
            return Err(NumberProblem::Malformed);
        }
        v = v * 10 + u64::from(b - b'0');
    }
    u32::try_from(v).map_err(|_| NumberProblem::Malformed)
}

/// Parses one signed integer token (already trimmed).
pub(crate) fn parse_i32(token: &[u8]) -> Result<i32, NumberProblem> {
    match token.strip_prefix(b"-") {
        Some(rest) => {
            let v = parse_u32(rest)?;
            0i32.checked_sub_unsigned(v).ok_or(NumberProblem::Malformed)
        }
        None => i32::try_from(parse_u32(token)?).map_err(|_| NumberProblem::Malformed),
    }
}

/// A number kind a list can hold: a fast scanner over the list's bytes, and
/// the exact token parser for anything the scanner declines.
pub(crate) trait ListNumber: Sized + Copy {
    /// Scans a number at the start of `bytes`: `Some((value, length))` when the
    /// fast path applies, `None` to fall back to [`ListNumber::parse_token`].
    fn scan(bytes: &[u8]) -> Option<(Self, usize)>;
    /// Parses one trimmed token exactly.
    fn parse_token(token: &[u8]) -> Result<Self, NumberProblem>;
}

impl ListNumber for f32 {
    #[inline(always)]
    fn scan(bytes: &[u8]) -> Option<(Self, usize)> {
        let negative = bytes.first() == Some(&b'-');
        let mut i = usize::from(negative);
        let mut mantissa: u32 = 0;
        let digits_start = i;
        // At most 8 digits before checking: 99_999_999 fits u32, and the
        // mantissa test below keeps the fast path exact.
        while i < bytes.len() && bytes[i].is_ascii_digit() && i - digits_start < 9 {
            mantissa = mantissa * 10 + u32::from(bytes[i] - b'0');
            i += 1;
        }
        let mut digits = i - digits_start;
        let mut decimals = 0;
        if i < bytes.len() && bytes[i] == b'.' {
            i += 1;
            while i < bytes.len() && bytes[i].is_ascii_digit() && digits < 9 {
                mantissa = mantissa * 10 + u32::from(bytes[i] - b'0');
                i += 1;
                digits += 1;
                decimals += 1;
            }
        }
        let ends = i == bytes.len() || matches!(bytes[i], b',' | b' ' | b'\t' | b'\r' | b'\n');
        if !ends || digits == 0 || mantissa > 1 << 24 || decimals >= POW10.len() {
            return None;
        }
        let v = mantissa as f32 / POW10[decimals];
        Some((if negative { -v } else { v }, i))
    }
    fn parse_token(token: &[u8]) -> Result<Self, NumberProblem> {
        parse_f32(token)
    }
}

impl ListNumber for u32 {
    #[inline(always)]
    fn scan(bytes: &[u8]) -> Option<(Self, usize)> {
        let mut v: u32 = 0;
        let mut i = 0;
        while i < bytes.len() && bytes[i].is_ascii_digit() && i < 9 {
            v = v * 10 + u32::from(bytes[i] - b'0');
            i += 1;
        }
        let ends = i == bytes.len() || matches!(bytes[i], b',' | b' ' | b'\t' | b'\r' | b'\n');
        (i > 0 && ends).then_some((v, i))
    }
    fn parse_token(token: &[u8]) -> Result<Self, NumberProblem> {
        parse_u32(token)
    }
}

impl ListNumber for i32 {
    fn scan(_: &[u8]) -> Option<(Self, usize)> {
        None
    }
    fn parse_token(token: &[u8]) -> Result<Self, NumberProblem> {
        parse_i32(token)
    }
}

/// Parses a comma-separated list, appending to `out`. Whitespace around numbers
/// is ignored, as is one trailing comma; an empty text is an empty list.
///
/// One pass over the bytes: each number is scanned in place; a token the fast
/// scanner declines (exponents, long mantissas, garbage) is cut at the next
/// comma and parsed exactly, or reported with its offset.
pub(crate) fn parse_list<T: ListNumber>(text: &[u8], out: &mut Vec<T>) -> Result<(), NumberError> {
    let first = out.len();
    // A number takes at least two bytes with its comma; `%f` floats about nine.
    out.reserve(text.len() / 8 + 1);
    let is_space = |b: u8| matches!(b, b' ' | b'\t' | b'\r' | b'\n');
    let mut i = 0;
    let n = text.len();
    loop {
        while i < n && is_space(text[i]) {
            i += 1;
        }
        if i == n {
            // End of text: fine after a comma only if the list is empty or this
            // is the one trailing comma.
            return Ok(());
        }
        let start = i;
        match T::scan(&text[i..]) {
            Some((v, len)) => {
                out.push(v);
                i += len;
            }
            None => {
                let end = text[i..]
                    .iter()
                    .position(|&b| b == b',')
                    .map_or(n, |p| i + p);
                let token = text[i..end].trim_ascii();
                match T::parse_token(token) {
                    Ok(v) => out.push(v),
                    Err(problem) => {
                        return Err(NumberError {
                            offset: start,
                            index: out.len() - first,
                            text: String::from_utf8_lossy(token).chars().take(40).collect(),
                            problem,
                        });
                    }
                }
                i = end;
            }
        }
        while i < n && is_space(text[i]) {
            i += 1;
        }
        if i == n {
            return Ok(());
        }
        if text[i] != b',' {
            // Something after a number other than a comma ("1 2", "1.5x").
            let end = text[start..]
                .iter()
                .position(|&b| b == b',')
                .map_or(n, |p| start + p);
            return Err(NumberError {
                offset: start,
                index: out.len() - 1 - first,
                text: String::from_utf8_lossy(text[start..end].trim_ascii())
                    .chars()
                    .take(40)
                    .collect(),
                problem: NumberProblem::Malformed,
            });
        }
        i += 1;
        // An empty token between two commas is an error, a trailing comma is not.
        let mut j = i;
        while j < n && is_space(text[j]) {
            j += 1;
        }
        if j < n && text[j] == b',' {
            return Err(NumberError {
                offset: j,
                index: out.len() - first,
                text: String::new(),
                problem: NumberProblem::Malformed,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_path_matches_std_exactly() {
        for s in [
            "0.000000",
            "-0.000000",
            "1.000000",
            "-1.000000",
            "0.123456",
            "16.777216",
            "0.1",
            "3.14159",
            ".5",
            "5.",
            "-.25",
            "1234567",
            "0.0000001",
            "16777216",
            "9.999999",
        ] {
            let want: f32 = s.parse().unwrap();
            let got = parse_f32(s.as_bytes()).unwrap();
            assert_eq!(got.to_bits(), want.to_bits(), "{s}");
        }
        // A brute-force sweep of six-decimal values in [-3, 3].
        for i in (-3_000_000..=3_000_000).step_by(997) {
            let s = format!("{:.6}", i as f64 / 1e6);
            assert_eq!(
                parse_f32(s.as_bytes()).unwrap().to_bits(),
                s.parse::<f32>().unwrap().to_bits(),
                "{s}"
            );
        }
    }

    #[test]
    fn slow_path_and_errors() {
        assert_eq!(parse_f32(b"1e-3"), Ok(1e-3));
        assert_eq!(parse_f32(b"2.5E2"), Ok(250.0));
        assert_eq!(parse_f32(b"123456789.123"), Ok(123_456_789.123));
        assert_eq!(parse_f32(b"nan"), Err(NumberProblem::NotFinite));
        assert_eq!(parse_f32(b"inf"), Err(NumberProblem::NotFinite));
        assert_eq!(parse_f32(b"1e39"), Err(NumberProblem::NotFinite));
        for bad in ["", ".", "-", "1.2.3", "1,0", "abc", "0x10"] {
            assert_eq!(
                parse_f32(bad.as_bytes()),
                Err(NumberProblem::Malformed),
                "{bad}"
            );
        }
        assert_eq!(parse_u32(b"4294967295"), Ok(u32::MAX));
        assert_eq!(parse_u32(b"4294967296"), Err(NumberProblem::Malformed));
        assert_eq!(parse_u32(b"-1"), Err(NumberProblem::Malformed));
        assert_eq!(parse_i32(b"-1"), Ok(-1));
        assert_eq!(parse_i32(b"-2147483648"), Ok(i32::MIN));
        assert_eq!(parse_i32(b"2147483648"), Err(NumberProblem::Malformed));
    }

    #[test]
    fn lists() {
        let mut v = Vec::new();
        parse_list::<f32>(b" 1.5 ,\r\n-2,\t3 ,", &mut v).unwrap();
        assert_eq!(v, [1.5, -2.0, 3.0]);
        let mut v: Vec<f32> = Vec::new();
        parse_list(b"  \n ", &mut v).unwrap();
        assert!(v.is_empty());
        let err = parse_list(b"1,2,,4", &mut v).unwrap_err();
        assert_eq!((err.index, err.offset), (2, 4));
        let err = parse_list::<u32>(b"1, 2, x7", &mut Vec::new()).unwrap_err();
        assert_eq!((err.index, err.offset, err.text.as_str()), (2, 6, "x7"));
        let err = parse_list::<f32>(b"1, 2 3, 4", &mut Vec::new()).unwrap_err();
        assert_eq!((err.index, err.offset, err.text.as_str()), (1, 3, "2 3"));
        let err = parse_list::<f32>(b"1.5x,2", &mut Vec::new()).unwrap_err();
        assert_eq!((err.index, err.text.as_str()), (0, "1.5x"));
        let mut v = Vec::new();
        parse_list::<f32>(b"1e3, 123456789.5 ,-0.000000", &mut v).unwrap();
        assert_eq!(v, [1000.0, 123456789.5, -0.0]);
        assert!(v[2].is_sign_negative());
        let mut v = Vec::new();
        parse_list::<u32>(b"4294967295,0", &mut v).unwrap();
        assert_eq!(v, [u32::MAX, 0]);
        assert!(parse_list::<u32>(b"4294967296", &mut Vec::new()).is_err());
        // Scanner and exact parser agree on every six-decimal value in a sweep.
        let text: String = (-2_000_000..=2_000_000)
            .step_by(331)
            .map(|i| format!("{:.6},", i as f64 / 1e6))
            .collect();
        let mut fast = Vec::new();
        parse_list::<f32>(text.as_bytes(), &mut fast).unwrap();
        let exact: Vec<f32> = text
            .trim_end_matches(',')
            .split(',')
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!(
            fast.iter().map(|f| f.to_bits()).collect::<Vec<_>>(),
            exact.iter().map(|f| f.to_bits()).collect::<Vec<_>>()
        );
    }
}
