//! Small statistics shared by the calibration and the benchmarks.

/// The median of some values (the mean of the middle two for an even count); NaN when empty.
pub fn median(values: &mut [f64]) -> f64 {
    values.sort_by(|a, b| a.total_cmp(b));
    let n = values.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => values[n / 2],
        _ => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

/// The `q` quantile (0 to 1) of values sorted ascending, interpolated linearly between the
/// order statistics (the "type 7" of Hyndman and Fan, R's and NumPy's default); NaN when empty.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    match sorted.get(lo + 1) {
        Some(&next) => sorted[lo] + frac * (next - sorted[lo]),
        None => sorted[lo],
    }
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        use super::quantile_sorted as q;
        let v: Vec<f64> = (1..=11).map(f64::from).collect();
        assert_eq!((q(&v, 0.1), q(&v, 0.5), q(&v, 0.9)), (2.0, 6.0, 10.0));
        assert_eq!(q(&[1.0, 2.0], 0.25), 1.25);
        assert_eq!((q(&[5.0], 0.9), q(&v, 0.0), q(&v, 1.0)), (5.0, 1.0, 11.0));
        assert!(q(&[], 0.5).is_nan());
    }

    #[test]
    fn odd_even_and_empty() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&mut []).is_nan());
    }
}
