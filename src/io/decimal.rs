//! Reading the plain decimal numbers of data tables quickly: Clinger's fast path.
//!
//! For a decimal `m · 10^e` whose significand `m` is at most 2⁵³ and whose exponent satisfies
//! |e| ≤ 22, `m` and `10^|e|` are both exact in `f64`, so one multiplication or division,
//! correctly rounded by IEEE 754, is the correctly rounded value of the decimal: exactly what `str::parse::<f64>` returns (W. D. Clinger, "How to read
//! floating point numbers accurately", PLDI 1990; the first step of Rust's own `dec2flt`).
//! Anything else (more digits, larger exponents, `inf`, `NaN`, stray characters) is left to
//! `str::parse`, so the value read never depends on which path read it.

/// Powers of ten exactly representable in `f64`.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// `text` as `str::parse::<f64>` reads it, when it is a plain decimal `[+-]digits[.digits]`
/// with an optional exponent `e[+-]digits` that the fast path reads exactly; `None` otherwise
/// (then call `str::parse`, which also gives the error).
#[inline]
pub fn parse_fast(text: &str) -> Option<f64> {
    let b = text.as_bytes();
    let mut i = 0;
    let negative = match b.first()? {
        b'-' => {
            i = 1;
            true
        }
        b'+' => {
            i = 1;
            false
        }
        _ => false,
    };
    // Digits go into `m` without overflow checks; at most 19 significant ones (leading zeros
    // skipped) are accepted, which always fit in a u64.
    let mut m: u64 = 0;
    let mut exponent: i64 = 0;
    let int_start = i;
    while i < b.len() && b[i] == b'0' {
        i += 1;
    }
    let sig_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        m = m.wrapping_mul(10).wrapping_add(u64::from(b[i] - b'0'));
        i += 1;
    }
    let mut significant = i - sig_start;
    let mut digits = i - int_start;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let frac_start = i;
        if significant == 0 {
            while i < b.len() && b[i] == b'0' {
                i += 1;
            }
        }
        let sig_frac = i;
        while i < b.len() && b[i].is_ascii_digit() {
            m = m.wrapping_mul(10).wrapping_add(u64::from(b[i] - b'0'));
            i += 1;
        }
        significant += i - sig_frac;
        digits += i - frac_start;
        exponent -= (i - frac_start) as i64;
    }
    if significant > 19 {
        return None;
    }
    if digits == 0 {
        return None;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        let negative_exponent = match b.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let start = i;
        let mut e: i64 = 0;
        while i < b.len() && b[i].is_ascii_digit() {
            if i - start >= 4 {
                return None;
            }
            e = e * 10 + i64::from(b[i] - b'0');
            i += 1;
        }
        if i == start {
            return None;
        }
        exponent += if negative_exponent { -e } else { e };
    }
    if i != b.len() || m > (1u64 << 53) {
        return None;
    }
    let v = m as f64;
    let v = if m == 0 {
        0.0
    } else if (0..=22).contains(&exponent) {
        v * POW10[exponent as usize]
    } else if (-22..0).contains(&exponent) {
        v / POW10[(-exponent) as usize]
    } else {
        return None;
    };
    Some(if negative { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::parse_fast;

    fn check(s: &str) {
        let want = s.parse::<f64>();
        // `None` is left to std.
        if let Some(v) = parse_fast(s) {
            let w = want.unwrap_or_else(|_| panic!("{s:?}: fast path read {v}, std refuses"));
            assert_eq!(v.to_bits(), w.to_bits(), "{s:?}: fast {v:?}, std {w:?}");
        }
    }

    #[test]
    fn reads_what_std_reads_bit_for_bit() {
        for s in [
            "0",
            "-0",
            "+0",
            "0.0",
            "-0.0",
            "1",
            "-1",
            "1.",
            ".5",
            "-.5",
            "0.0075",
            "101.5119767",
            "-47.44870554",
            "1e5",
            "1E5",
            "1e-5",
            "1.5e+07",
            "-2.5e-22",
            "9007199254740992",
            "9007199254740993",
            "123456789012345678",
            "1234567890123456789",
            "12345678901234567890",
            "0.1",
            "0.3",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            "00001.25",
            "0.000000000000000000000000001",
            "1e0000",
            "1e00001",
            "",
            "-",
            "+",
            ".",
            "e5",
            "1e",
            "1e+",
            "1.2.3",
            "1-",
            "--1",
            "inf",
            "NaN",
            "1,5",
            " 1",
            "1 ",
            "0x10",
        ] {
            check(s);
        }
        // Random decimals of the widths data files hold.
        let mut x = 0x2545_F491_4F6C_DD1D_u64;
        for k in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let digits = 1 + (x % 19) as usize;
            let mantissa =
                (x >> 8) % 10u64.pow(digits.min(19) as u32 - 1).max(1) * 10 + (x >> 3) % 10;
            let text = mantissa.to_string();
            let point = (x >> 40) as usize % (text.len() + 1);
            let sign = if k % 3 == 0 { "-" } else { "" };
            let s = format!("{sign}{}.{}", &text[..point], &text[point..]);
            check(&s);
            let e = (x >> 50) as i64 % 30 - 15;
            check(&format!("{s}e{e}"));
        }
    }

    #[test]
    fn takes_the_usual_table_numbers() {
        for s in [
            "101.5119767",
            "-0.0075",
            "0",
            "1.5e-05",
            "-47.44870554",
            "0.0017",
        ] {
            assert!(parse_fast(s).is_some(), "{s}");
        }
    }
}
