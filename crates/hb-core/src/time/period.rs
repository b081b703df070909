//! The period of a sampled motion, read off its returns to a section: the upward crossings of
//! state 0 through its mean over a window, located on the cubic through the four samples
//! around each crossing (error `O(dt^4)`, where straight lines between samples are off by
//! `O(dt^2)`: at 200 samples per period about `1e-5` of a period, too close to the `1e-4` the
//! tests below ask for).

use crate::time::simulate::Trajectory;

/// The relative agreement asked of three successive periods, and of the states at the four
/// returns that bound them ([`settled_period`]).
pub const PERIOD_AGREEMENT: f64 = 1e-4;

/// One upward crossing of the section: its time, the first `n` states there, and how far
/// the two cubics through the samples around it disagree on those states (an estimate of the
/// interpolation's error).
struct Return {
    t: f64,
    x: Vec<f64>,
    error: f64,
}

/// The weights of the cubic through samples at `-1, 0, 1, 2` (uniform spacing), at `u`.
fn cubic_weights(u: f64) -> [f64; 4] {
    [
        -u * (u - 1.0) * (u - 2.0) / 6.0,
        (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0,
        -(u + 1.0) * u * (u - 2.0) / 2.0,
        (u + 1.0) * u * (u - 1.0) / 6.0,
    ]
}

/// A crossing located on an interpolant: the fraction `s` of the interval between samples
/// `k - 1` and `k`, and the samples' indices with their weights there.
type Located = (f64, [(usize, f64); 4]);

/// The crossing of component 0 through `level` between samples `k - 1` and `k`
/// (`values[k - 1][0] < level <= values[k][0]`) on the cubic through samples
/// `first ..= first + 3` (which must hold both), by regula falsi (Illinois).
fn on_cubic(values: &[Vec<f64>], first: usize, k: usize, level: f64) -> Located {
    let nodes: [f64; 4] = std::array::from_fn(|j| values[first + j][0] - level);
    // Sample `k - 1` sits at position `k - 1 - first - 1` of the nodes `-1, 0, 1, 2`.
    let p0 = (k - first) as f64 - 2.0;
    let f = |s: f64| {
        cubic_weights(p0 + s)
            .iter()
            .zip(&nodes)
            .map(|(w, v)| w * v)
            .sum::<f64>()
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    let (mut f_lo, mut f_hi) = (values[k - 1][0] - level, values[k][0] - level);
    let mut s = f_lo / (f_lo - f_hi);
    // Illinois: the retained end's value is halved when the same end is kept twice, so the
    // bracket shrinks on both sides; 60 iterations reach rounding from any bracket.
    let mut kept = 0i8;
    for _ in 0..60 {
        if hi - lo <= 1e-14 {
            break;
        }
        s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        let fs = f(s);
        if fs == 0.0 {
            break;
        }
        if fs < 0.0 {
            (lo, f_lo) = (s, fs);
            if kept == -1 {
                f_hi *= 0.5;
            }
            kept = -1;
        } else {
            (hi, f_hi) = (s, fs);
            if kept == 1 {
                f_lo *= 0.5;
            }
            kept = 1;
        }
    }
    let w = cubic_weights(p0 + s);
    (s, std::array::from_fn(|j| (first + j, w[j])))
}

/// The crossing between samples `k - 1` and `k` on the cubic through `k - 2 ..= k + 1`, and
/// a second estimate on the cubic shifted by one sample (forward, else backward); on the
/// straight line where too few samples exist.
fn locate(values: &[Vec<f64>], k: usize, level: f64) -> (Located, Option<Located>) {
    let len = values.len();
    if k < 2 || k + 1 >= len {
        let (a, b) = (values[k - 1][0] - level, values[k][0] - level);
        let s = a / (a - b);
        let w = [(k - 1, 1.0 - s), (k, s), (k, 0.0), (k, 0.0)];
        return ((s, w), None);
    }
    let main = on_cubic(values, k - 2, k, level);
    let other = if k + 2 < len {
        Some(on_cubic(values, k - 1, k, level))
    } else if k >= 3 {
        Some(on_cubic(values, k - 3, k, level))
    } else {
        None
    };
    (main, other)
}

/// The first `n` states of `values` at the weights `w`.
fn states(values: &[Vec<f64>], w: &[(usize, f64); 4], n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| w.iter().map(|&(j, wj)| wj * values[j][i]).sum())
        .collect()
}

/// The upward crossings of component 0 through `level` in `values` (sampled at `times`,
/// uniformly), with the first `n` states at each.
fn returns(times: &[f64], values: &[Vec<f64>], level: f64, n: usize) -> Vec<Return> {
    let mut out = Vec::new();
    for k in 1..values.len() {
        if !(values[k - 1][0] < level && values[k][0] >= level) {
            continue;
        }
        let ((s, w), other) = locate(values, k, level);
        let x = states(values, &w, n);
        let error = other.map_or(0.0, |(_, w2)| {
            let x2 = states(values, &w2, n);
            x.iter()
                .zip(&x2)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        });
        out.push(Return {
            t: times[k - 1] + s * (times[k] - times[k - 1]),
            x,
            error,
        });
    }
    out
}

/// The mean of component 0 over `values`.
fn mean(values: &[Vec<f64>]) -> f64 {
    values.iter().map(|v| v[0]).sum::<f64>() / values.len() as f64
}

/// The last period among `r` if the last three intervals agree to [`PERIOD_AGREEMENT`].
fn agreeing_period(r: &[Return]) -> Option<f64> {
    let k = r.len();
    if k < 4 {
        return None;
    }
    let periods = [
        r[k - 1].t - r[k - 2].t,
        r[k - 2].t - r[k - 3].t,
        r[k - 3].t - r[k - 4].t,
    ];
    let t = periods[0];
    let spread = periods.iter().map(|q| (q - t).abs()).fold(0.0, f64::max);
    (t > 0.0 && spread <= PERIOD_AGREEMENT * t).then_some(t)
}

/// The period of the motion in the second half of `traj`, from the last three intervals
/// between upward crossings of state 0 through its mean there, if they agree to `1e-4`.
pub fn estimate_period(traj: &Trajectory) -> Option<f64> {
    let half = traj.values.len() / 2;
    let tail = &traj.values[half..];
    if tail.is_empty() {
        return None;
    }
    agreeing_period(&returns(&traj.times[half..], tail, mean(tail), 0))
}

/// The period of the motion sampled by `values` (the first `n` entries of each are the
/// states) at the uniform `times`, when it has settled on a cycle: the last three intervals
/// between upward crossings of state 0 through its mean over the samples agree to
/// [`PERIOD_AGREEMENT`], and so do the states at the four crossings that bound them, relative
/// to the largest state over the last period. The second test keeps a motion whose period
/// has settled while its amplitude has not (near a Hopf bifurcation the period hardly depends
/// on the amplitude) from counting as settled.
pub fn settled_period(times: &[f64], values: &[Vec<f64>], n: usize) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let r = returns(times, values, mean(values), n);
    let t = agreeing_period(&r)?;
    let last = &r[r.len() - 4..];
    let from = times.partition_point(|&s| s < last[2].t);
    let size = values[from..]
        .iter()
        .flat_map(|v| v[..n].iter())
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    let drift = last
        .windows(2)
        .map(|w| {
            let change = w[0]
                .x
                .iter()
                .zip(&w[1].x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0_f64, f64::max);
            change - w[0].error - w[1].error
        })
        .fold(0.0_f64, f64::max);
    (drift <= PERIOD_AGREEMENT * size).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Samples of `x = (c + a(t) cos(w t + 0.3 sin(w t)), ...)` at `dt`, a cycle with a
    /// second harmonic so that crossings are not symmetric.
    fn sampled(w: f64, dt: f64, len: usize, amplitude: impl Fn(f64) -> f64) -> Trajectory {
        let times: Vec<f64> = (0..len).map(|k| k as f64 * dt).collect();
        let values = times
            .iter()
            .map(|&t| {
                let phase = w * t + 0.3 * (w * t).sin();
                vec![0.5 + amplitude(t) * phase.cos(), amplitude(t) * phase.sin()]
            })
            .collect();
        Trajectory {
            times,
            values,
            dim: 2,
        }
    }

    #[test]
    fn the_cubic_crossings_give_the_period_far_below_the_sample_spacing() {
        // 2 pi / 1.3 sampled 60 times per period: straight lines would be off by ~1e-4.
        let w = 1.3;
        let period = 2.0 * PI / w;
        let traj = sampled(w, period / 60.0, 600, |_| 1.0);
        let t = settled_period(&traj.times, &traj.values, 2).expect("settled");
        assert!((t - period).abs() < 1e-7 * period, "{t} against {period}");
        let t2 = estimate_period(&traj).expect("period");
        assert!((t2 - period).abs() < 1e-7 * period, "{t2} against {period}");
    }

    #[test]
    fn a_growing_amplitude_at_a_fixed_period_has_not_settled() {
        // The period is exact, the amplitude grows by 0.5 % per period.
        let w = 1.0;
        let growth = |t: f64| (0.005 * t * w / (2.0 * PI)).exp();
        let traj = sampled(w, 2.0 * PI / 200.0, 2000, growth);
        assert!(estimate_period(&traj).is_some());
        assert_eq!(settled_period(&traj.times, &traj.values, 2), None);
        // Without the growth, the same motion has settled.
        let steady = sampled(w, 2.0 * PI / 200.0, 2000, |_| 1.0);
        assert!(settled_period(&steady.times, &steady.values, 2).is_some());
    }

    #[test]
    fn too_few_crossings_are_no_period() {
        let traj = sampled(1.0, 0.05, 300, |_| 1.0);
        // 15 time units: about two periods.
        assert_eq!(settled_period(&traj.times, &traj.values, 2), None);
        assert_eq!(settled_period(&[], &[], 2), None);
    }
}
