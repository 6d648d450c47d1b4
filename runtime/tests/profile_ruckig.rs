//! Durations of synchronised free moves against Ruckig with unlimited jerk
//! (tests/data/ruckig_free_moves.csv, see docs/decisions-peers.md): 20
//! one-axis and 20 six-axis moves with non-zero boundary velocities, case 38
//! with a blocked interval. Each law is also sampled: it ends on its goal and
//! stays within its limits.

use lm::profile::{AxisMove, AxisState, Limits, SyncOptions, SyncProfile};

struct Case {
    id: usize,
    moves: Vec<AxisMove>,
    limits: Vec<Limits>,
    duration: f64,
}

fn cases() -> Vec<Case> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/ruckig_free_moves.csv"
    );
    let text = std::fs::read_to_string(path).expect("reference data present");
    let mut cases: Vec<Case> = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<f64> = line
            .split(',')
            .map(|x| x.parse().expect("number"))
            .collect();
        let id = f[0] as usize;
        if !matches!(cases.last(), Some(c) if c.id == id) {
            cases.push(Case {
                id,
                moves: Vec::new(),
                limits: Vec::new(),
                duration: f[9],
            });
        }
        let case = cases.last_mut().expect("just pushed");
        assert_eq!(case.moves.len(), f[2] as usize, "axis order in case {id}");
        case.moves.push(AxisMove::new(
            AxisState::new(f[3], f[4]),
            AxisState::new(f[5], f[6]),
        ));
        case.limits
            .push(Limits::new(f[7], f[8]).expect("valid limits"));
        assert_eq!(case.duration, f[9]);
    }
    cases
}

#[test]
fn reference_has_all_cases() {
    let cases = cases();
    assert_eq!(cases.len(), 40);
    assert_eq!(cases.iter().filter(|c| c.moves.len() == 1).count(), 20);
    assert_eq!(cases.iter().filter(|c| c.moves.len() == 6).count(), 20);
}

#[test]
fn synchronised_durations_match_ruckig() {
    let mut worst: f64 = 0.0;
    for case in cases() {
        let sync = SyncProfile::plan(&case.moves, &case.limits, &SyncOptions::default())
            .unwrap_or_else(|e| panic!("case {}: {e}", case.id));
        let diff = (sync.duration() - case.duration).abs();
        worst = worst.max(diff);
        assert!(
            diff < 1e-9,
            "case {}: {} s, Ruckig {} s",
            case.id,
            sync.duration(),
            case.duration
        );
    }
    assert!(worst < 1e-9);
}

#[test]
fn one_axis_shortest_matches_ruckig() {
    for case in cases().iter().filter(|c| c.moves.len() == 1) {
        let profile = case.moves[0].shortest(&case.limits[0]).expect("feasible");
        assert_eq!(
            case.moves[0].shortest_time(&case.limits[0]),
            Ok(profile.duration())
        );
        assert!(
            (profile.duration() - case.duration).abs() < 1e-9,
            "case {}",
            case.id
        );
    }
}

#[test]
fn case_38_is_pushed_past_a_blocked_interval() {
    let cases = cases();
    let case = cases.iter().find(|c| c.id == 38).expect("case 38");
    let shortest = case
        .moves
        .iter()
        .zip(&case.limits)
        .map(|(m, l)| m.durations(l).expect("valid").shortest)
        .fold(0.0, f64::max);
    let blocked = case.moves[0]
        .durations(&case.limits[0])
        .expect("valid")
        .blocked
        .expect("axis 0 has a blocked interval");
    assert!(blocked.from < shortest && shortest < blocked.until);
    assert!((blocked.until - case.duration).abs() < 1e-9);
    assert!(case.duration > shortest + 1.0);
}

#[test]
fn sampled_laws_reach_goals_within_limits() {
    for case in cases() {
        let sync = SyncProfile::plan(&case.moves, &case.limits, &SyncOptions::default())
            .expect("feasible");
        for ((profile, mv), lim) in sync.profiles().iter().zip(&case.moves).zip(&case.limits) {
            let steps = (sync.duration() / 1e-3).ceil() as usize;
            let mut prev = profile.sample(0.0);
            assert_eq!(prev.pos, mv.from.pos);
            for k in 1..=steps {
                let t = (k as f64 * 1e-3).min(sync.duration());
                let s = profile.sample(t);
                assert!(
                    s.vel.abs() <= lim.velocity * (1.0 + 1e-12),
                    "case {}",
                    case.id
                );
                assert!(s.acc.abs() <= lim.acceleration * (1.0 + 1e-12));
                // the velocity is the derivative of the position
                let dt = t - ((k - 1) as f64 * 1e-3);
                let mean = 0.5 * (prev.vel + s.vel);
                assert!(
                    ((s.pos - prev.pos) - mean * dt).abs()
                        < 1e-9 + 0.5 * lim.acceleration * dt * dt
                );
                prev = s;
            }
            let end = profile.sample(sync.duration());
            assert!((end.pos - mv.to.pos).abs() < 1e-12 && (end.vel - mv.to.vel).abs() < 1e-12);
            let phases = profile.phases();
            let last = phases[3];
            let reached =
                last.pos + last.vel * last.duration + 0.5 * last.acc * last.duration.powi(2);
            assert!(
                (reached - mv.to.pos).abs() < 1e-9,
                "case {}: law ends at {reached}, goal {}",
                case.id,
                mv.to.pos
            );
            assert!((last.vel + last.acc * last.duration - mv.to.vel).abs() < 1e-9);
            assert!((profile.duration() - sync.duration()).abs() < 1e-12);
        }
    }
}
