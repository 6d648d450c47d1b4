//! Properties of profiles over random moves: rest-to-rest durations equal the
//! analytic time, C = 0.5 doubles them, sampled laws (at 1 ms) respect every
//! limit and land on their goals, imposed durations are kept exactly, and the
//! synchronised duration is the smallest every axis can take — checked against
//! an independent oracle (the reachable-displacement interval of a double
//! integrator in a fixed time, scanned), not against the closed forms.

use lm::profile::{
    stop, AxisMove, AxisState, Limits, SyncError, SyncOptions, SyncProfile, Timing, MAX_AXES,
};
use proptest::prelude::*;

/// Analytic rest-to-rest time of one axis [s].
fn rest_to_rest_time(d: f64, v: f64, a: f64) -> f64 {
    let d = d.abs();
    if d >= v * v / a {
        d / v + v / a
    } else {
        2.0 * (d / a).sqrt()
    }
}

/// Largest displacement in exactly `t` from `v0` to `v1`: +a to a peak,
/// cruise at vmax if reached, −a down to v1 (the oracle's one formula).
fn max_displacement(t: f64, v0: f64, v1: f64, vmax: f64, a: f64) -> f64 {
    let vp = 0.5 * (a * t + v0 + v1);
    let top = vp.min(vmax);
    let ramps = (top * top - v0 * v0) / (2.0 * a) + (top * top - v1 * v1) / (2.0 * a);
    let cruise = if vp > vmax {
        vmax * (t - (vmax - v0) / a - (vmax - v1) / a)
    } else {
        0.0
    };
    ramps + cruise
}

fn oracle_feasible(t: f64, mv: &AxisMove, l: &Limits, slack: f64) -> bool {
    let (v0, v1, vmax, a) = (mv.from.vel, mv.to.vel, l.velocity, l.acceleration);
    let d = mv.to.pos - mv.from.pos;
    t >= (v1 - v0).abs() / a - slack
        && d <= max_displacement(t, v0, v1, vmax, a) + slack
        && -d <= max_displacement(t, -v0, -v1, vmax, a) + slack
}

/// Shortest time of one axis: the better of "up first" and "down first"
/// (both tried, the feasible one kept).
fn oracle_shortest(mv: &AxisMove, l: &Limits) -> f64 {
    let (vmax, a) = (l.velocity, l.acceleration);
    let mut best = f64::INFINITY;
    for s in [1.0, -1.0] {
        let (d, v0, v1) = (
            s * (mv.to.pos - mv.from.pos),
            s * mv.from.vel,
            s * mv.to.vel,
        );
        let vp2 = a * d + 0.5 * (v0 * v0 + v1 * v1);
        if vp2 < 0.0 {
            continue;
        }
        let vp = vp2.sqrt();
        if vp < v0.max(v1) - 1e-12 {
            continue;
        }
        let t = if vp <= vmax {
            (2.0 * vp - v0 - v1) / a
        } else {
            let ramps = (2.0 * vmax * vmax - v0 * v0 - v1 * v1) / (2.0 * a);
            (2.0 * vmax - v0 - v1) / a + (d - ramps) / vmax
        };
        best = best.min(t);
    }
    best
}

/// One axis: kind 0 rest to rest, 1 free ends, 2 braking past, 3 at speed near
/// the goal (blocked intervals), from parameters in [0, 1).
fn axis(kind: u8, x: [f64; 6]) -> (AxisMove, Limits) {
    let vmax = 0.5 + 2.5 * x[0];
    let a = 0.5 + 9.5 * x[1];
    let p0 = -2.0 + 4.0 * x[2];
    let sign = if x[5] < 0.5 { 1.0 } else { -1.0 };
    let (v0, p1, v1) = match kind {
        0 => (0.0, -2.0 + 4.0 * x[3], 0.0),
        1 => (
            vmax * (2.0 * x[3] - 1.0),
            -2.0 + 4.0 * x[4],
            vmax * (2.0 * x[5] - 1.0),
        ),
        2 => {
            let v0 = sign * vmax * (0.6 + 0.4 * x[3]);
            (v0, p0 + (0.1 + 0.6 * x[4]) * v0 * v0.abs() / (2.0 * a), 0.0)
        }
        _ => {
            let v = sign * vmax * (0.7 + 0.3 * x[3]);
            (v, p0 + v * (0.05 + 0.3 * x[4]), v * (0.8 + 0.2 * x[5]))
        }
    };
    (
        AxisMove::new(AxisState::new(p0, v0), AxisState::new(p1, v1)),
        Limits::new(vmax, a).unwrap(),
    )
}

fn axes_strategy() -> impl Strategy<Value = Vec<(AxisMove, Limits)>> {
    prop::collection::vec((0u8..4, prop::array::uniform6(0.0f64..1.0)), 1..=MAX_AXES)
        .prop_map(|v| v.into_iter().map(|(k, x)| axis(k, x)).collect())
}

fn split(axes: &[(AxisMove, Limits)]) -> (Vec<AxisMove>, Vec<Limits>) {
    axes.iter().copied().unzip()
}

/// Samples every ms: limits hold, velocity integrates to position, the end is
/// the goal.
fn check_samples(
    sync: &SyncProfile,
    moves: &[AxisMove],
    limits: &[Limits],
) -> Result<(), TestCaseError> {
    let dt = 1e-3;
    let steps = (sync.duration() / dt).ceil() as usize;
    for ((p, mv), l) in sync.profiles().iter().zip(moves).zip(limits) {
        prop_assert!((p.duration() - sync.duration()).abs() < 1e-12);
        let mut prev = p.sample(0.0);
        prop_assert!(
            (prev.pos - mv.from.pos).abs() < 1e-12 && (prev.vel - mv.from.vel).abs() < 1e-12
        );
        for k in 1..=steps {
            let t = (k as f64 * dt).min(sync.duration());
            let s = p.sample(t);
            prop_assert!(
                s.vel.abs() <= l.velocity * (1.0 + 1e-9),
                "v {} > {}",
                s.vel,
                l.velocity
            );
            prop_assert!(s.acc.abs() <= l.acceleration * (1.0 + 1e-12));
            let h = t - (k - 1) as f64 * dt;
            let step = s.pos - prev.pos - 0.5 * (prev.vel + s.vel) * h;
            prop_assert!(step.abs() <= 1e-9 + 0.5 * l.acceleration * h * h);
            prop_assert!((s.vel - prev.vel).abs() <= l.acceleration * h * (1.0 + 1e-9) + 1e-12);
            prev = s;
        }
        let last = p.phases()[3];
        let pos = last.pos + last.vel * last.duration + 0.5 * last.acc * last.duration.powi(2);
        prop_assert!(
            (pos - mv.to.pos).abs() < 1e-9,
            "law ends at {} for goal {}",
            pos,
            mv.to.pos
        );
        prop_assert!((last.vel + last.acc * last.duration - mv.to.vel).abs() < 1e-9);
        let end = p.sample(sync.duration());
        prop_assert!(end.pos == mv.to.pos && end.vel == mv.to.vel);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn rest_to_rest_takes_the_analytic_time(
        axes in prop::collection::vec((-3.0f64..3.0, -3.0f64..3.0, 0.1f64..3.0, 0.1f64..10.0), 1..=MAX_AXES)
    ) {
        let moves: Vec<_> = axes.iter().map(|&(p0, p1, _, _)| AxisMove::rest_to_rest(p0, p1)).collect();
        let limits: Vec<_> = axes.iter().map(|&(_, _, v, a)| Limits::new(v, a).unwrap()).collect();
        let analytic = axes.iter().map(|&(p0, p1, v, a)| rest_to_rest_time(p1 - p0, v, a)).fold(0.0, f64::max);
        let sync = SyncProfile::plan(&moves, &limits, &SyncOptions::default()).unwrap();
        prop_assert!((sync.duration() - analytic).abs() < 1e-9, "{} vs {}", sync.duration(), analytic);
        let half = SyncOptions { timing: Timing::Fastest { speed: 0.5 }, ..SyncOptions::default() };
        let slow = SyncProfile::plan(&moves, &limits, &half).unwrap();
        prop_assert!((slow.duration() - 2.0 * analytic).abs() < 1e-9);
        let scaled: Vec<_> = limits.iter().map(|l| l.scaled(0.5).unwrap()).collect();
        check_samples(&slow, &moves, &scaled)?;
    }

    #[test]
    fn synchronised_moves_respect_limits_and_reach_goals(axes in axes_strategy()) {
        let (moves, limits) = split(&axes);
        let sync = SyncProfile::plan(&moves, &limits, &SyncOptions::default()).unwrap();
        check_samples(&sync, &moves, &limits)?;
    }

    #[test]
    fn synchronised_duration_is_the_smallest_all_axes_take(axes in axes_strategy()) {
        let (moves, limits) = split(&axes);
        let sync = SyncProfile::plan(&moves, &limits, &SyncOptions::default()).unwrap();
        let t = sync.duration();
        let lower = moves.iter().zip(&limits).map(|(m, l)| oracle_shortest(m, l)).fold(0.0, f64::max);
        prop_assert!(t >= lower - 1e-9);
        prop_assert!(moves.iter().zip(&limits).all(|(m, l)| oracle_feasible(t, m, l, 1e-9)));
        if t > lower + 1e-9 {
            // nothing shorter works: just below, and on a fine scan from the lower bound
            let below = t - 1e-7;
            prop_assert!(!moves.iter().zip(&limits).all(|(m, l)| oracle_feasible(below, m, l, 0.0)));
            let mut s = lower;
            while s < t - 1e-6 {
                prop_assert!(!moves.iter().zip(&limits).all(|(m, l)| oracle_feasible(s, m, l, 0.0)), "{} feasible before {}", s, t);
                s += 1e-3;
            }
        }
    }

    #[test]
    fn one_axis_shortest_matches_the_oracle(kind in 0u8..4, x in prop::array::uniform6(0.0f64..1.0)) {
        let (mv, l) = axis(kind, x);
        let p = mv.shortest(&l).unwrap();
        prop_assert!((p.duration() - oracle_shortest(&mv, &l)).abs() < 1e-9);
    }

    #[test]
    fn imposed_durations_are_kept(axes in axes_strategy(), extra in 0.0f64..5.0) {
        let (moves, limits) = split(&axes);
        let fastest = SyncProfile::plan(&moves, &limits, &SyncOptions::default()).unwrap();
        let wanted = fastest.duration() + extra;
        let options = SyncOptions { timing: Timing::Duration(wanted), ..SyncOptions::default() };
        match SyncProfile::plan(&moves, &limits, &options) {
            Ok(sync) => {
                prop_assert_eq!(sync.duration(), wanted);
                check_samples(&sync, &moves, &limits)?;
            }
            Err(SyncError::DurationBlocked { requested, axis, from, until }) => {
                prop_assert_eq!(requested, wanted);
                prop_assert!(from < wanted && wanted < until);
                prop_assert!(!oracle_feasible(wanted, &moves[axis], &limits[axis], -1e-9));
            }
            Err(e) => prop_assert!(false, "unexpected {}", e),
        }
        let short = SyncOptions { timing: Timing::Duration(fastest.duration() * 0.99 - 1e-6), ..SyncOptions::default() };
        match SyncProfile::plan(&moves, &limits, &short) {
            Err(SyncError::DurationTooShort { shortest, .. }) => prop_assert_eq!(shortest, fastest.duration()),
            other => prop_assert!(false, "expected too short, got {:?}", other),
        }
    }

    #[test]
    fn period_rounding_lands_on_a_sample(axes in axes_strategy()) {
        let (moves, limits) = split(&axes);
        let period = 0.02;
        let free = SyncProfile::plan(&moves, &limits, &SyncOptions::default()).unwrap();
        let options = SyncOptions { period: Some(period), ..SyncOptions::default() };
        let sync = SyncProfile::plan(&moves, &limits, &options).unwrap();
        let k = sync.duration() / period;
        prop_assert!((k - k.round()).abs() < 1e-9);
        prop_assert!(sync.duration() >= free.duration() - 1e-9);
        prop_assert!(moves.iter().zip(&limits).all(|(m, l)| oracle_feasible(sync.duration(), m, l, 1e-9)));
        check_samples(&sync, &moves, &limits)?;
    }

    #[test]
    fn synchronised_stop_halts_every_axis_together(
        axes in prop::collection::vec((-2.0f64..2.0, -1.0f64..1.0, 0.5f64..3.0, 0.5f64..10.0), 1..=MAX_AXES)
    ) {
        let states: Vec<_> = axes.iter().map(|&(p, v, vmax, _)| AxisState::new(p, v * vmax)).collect();
        let limits: Vec<_> = axes.iter().map(|&(_, _, v, a)| Limits::new(v, a).unwrap()).collect();
        let sync = SyncProfile::stop(&states, &limits).unwrap();
        let slowest = states.iter().zip(&limits).map(|(s, l)| s.vel.abs() / l.acceleration).fold(0.0, f64::max);
        prop_assert!((sync.duration() - slowest).abs() < 1e-12);
        for ((p, s), l) in sync.profiles().iter().zip(&states).zip(&limits) {
            prop_assert!(p.deceleration().abs() <= l.acceleration * (1.0 + 1e-12));
            let end = p.sample(sync.duration());
            prop_assert!(end.vel == 0.0);
            prop_assert!((end.pos - (s.pos + 0.5 * s.vel * sync.duration())).abs() < 1e-12);
            let mid = p.sample(0.5 * sync.duration());
            prop_assert!(mid.vel * s.vel >= 0.0);
        }
    }

    #[test]
    fn a_too_fast_start_brakes_to_the_limit_first(
        over in 1.05f64..3.0, kind in 0u8..4, x in prop::array::uniform6(0.0f64..1.0)
    ) {
        let (mut mv, l) = axis(kind, x);
        mv.from.vel = if mv.from.vel == 0.0 { l.velocity * over } else { mv.from.vel.signum() * l.velocity * over };
        let p = mv.shortest(&l).unwrap();
        let tb = (over - 1.0) * l.velocity / l.acceleration;
        prop_assert!((p.brake_time() - tb).abs() < 1e-12);
        let mut t = tb;
        while t < p.duration() {
            prop_assert!(p.sample(t).vel.abs() <= l.velocity * (1.0 + 1e-9));
            prop_assert!(p.sample(t).acc.abs() <= l.acceleration * (1.0 + 1e-12));
            t += 1e-3;
        }
        let last = p.phases()[3];
        let pos = last.pos + last.vel * last.duration + 0.5 * last.acc * last.duration.powi(2);
        prop_assert!((pos - mv.to.pos).abs() < 1e-9);
    }
}

#[test]
fn full_deceleration_stop() {
    let l = Limits::new(1.0, 2.0).unwrap();
    let p = stop::at_full_deceleration(AxisState::new(1.0, -3.0), &l).unwrap();
    assert_eq!(p.duration(), 1.5);
    assert_eq!(p.deceleration(), 2.0);
    assert!((p.sample(1.5).pos - (1.0 - 2.25)).abs() < 1e-12);
    assert!(matches!(
        stop::within(AxisState::new(0.0, 1.0), &l, 0.1),
        Err(lm::profile::AxisError::DurationTooShort { shortest, .. }) if shortest == 0.5
    ));
}

#[test]
fn sync_argument_errors() {
    let l = Limits::new(1.0, 1.0).unwrap();
    let mv = AxisMove::rest_to_rest(0.0, 1.0);
    let opts = SyncOptions::default();
    assert_eq!(
        SyncProfile::plan(&[mv; 9], &[l; 9], &opts),
        Err(SyncError::TooManyAxes {
            count: 9,
            max: MAX_AXES
        })
    );
    assert_eq!(
        SyncProfile::plan(&[mv; 2], &[l; 3], &opts),
        Err(SyncError::CountMismatch {
            states: 2,
            limits: 3
        })
    );
    let fast = SyncOptions {
        timing: Timing::Fastest { speed: 2.0 },
        ..opts
    };
    assert_eq!(
        SyncProfile::plan(&[mv], &[l], &fast),
        Err(SyncError::InvalidSpeed { value: 2.0 })
    );
    let bad = Limits {
        velocity: 1.0,
        acceleration: 0.0,
    };
    assert!(matches!(
        SyncProfile::plan(&[mv, mv], &[l, bad], &opts),
        Err(SyncError::Axis { axis: 1, .. })
    ));
    let p = SyncOptions {
        period: Some(0.0),
        ..opts
    };
    assert_eq!(
        SyncProfile::plan(&[mv], &[l], &p),
        Err(SyncError::InvalidPeriod { value: 0.0 })
    );
    let short = SyncOptions {
        timing: Timing::Duration(1.0),
        ..opts
    };
    assert_eq!(
        SyncProfile::plan(&[mv], &[l], &short),
        Err(SyncError::DurationTooShort {
            requested: 1.0,
            shortest: 2.0
        })
    );
}
