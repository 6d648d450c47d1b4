//! The cases of the thesis' Figure III.3 ("profils typiques d'une loi de
//! vitesse trapézoïdale"), one table row each, with durations and phases
//! worked out by hand (a = 1, vmax = 1 unless stated): rising and falling
//! trapezoids and triangles, start or end above the cruise, a cruise that
//! ends the move, braking past the goal and coming back, backing up for a
//! run-up, starting away from the goal, starting above the velocity limit,
//! and the axis that is already at speed with a blocked interval.

use lm::profile::{AxisError, AxisMove, AxisState, Limits, Profile};

struct Row {
    name: &'static str,
    from: (f64, f64),
    to: (f64, f64),
    limits: (f64, f64),
    /// None: the shortest law.
    duration: Option<f64>,
    /// T, T_A, A, cruise time, cruise velocity, T_D, D.
    expect: [f64; 7],
}

fn rows() -> Vec<Row> {
    let s = 0.3f64.sqrt();
    let h = 0.5f64.sqrt();
    let vc55 = (1.45 + 0.1025f64.sqrt()) / 2.0;
    let vc4 = (-2.0 + 2.0f64.sqrt()) / 2.0;
    let unit = (1.0, 1.0);
    vec![
        Row {
            name: "rest to rest, trapezoid",
            from: (0.0, 0.0),
            to: (3.0, 0.0),
            limits: unit,
            duration: None,
            expect: [4.0, 1.0, 1.0, 2.0, 1.0, 1.0, -1.0],
        },
        Row {
            name: "rest to rest, triangle",
            from: (0.0, 0.0),
            to: (0.5, 0.0),
            limits: unit,
            duration: None,
            expect: [2.0 * h, h, 1.0, 0.0, h, h, -1.0],
        },
        Row {
            name: "rest to rest, slower than shortest",
            from: (0.0, 0.0),
            to: (3.0, 0.0),
            limits: unit,
            duration: Some(6.0),
            expect: [
                6.0,
                (6.0 - 24.0f64.sqrt()) / 2.0,
                1.0,
                24.0f64.sqrt(),
                (6.0 - 24.0f64.sqrt()) / 2.0,
                (6.0 - 24.0f64.sqrt()) / 2.0,
                -1.0,
            ],
        },
        Row {
            name: "start above the cruise: decelerate, cruise, decelerate",
            from: (0.0, 1.0),
            to: (2.0, 0.0),
            limits: unit,
            duration: Some(4.0),
            expect: [4.0, 0.5, -1.0, 3.0, 0.5, 0.5, -1.0],
        },
        Row {
            name: "end above the cruise: accelerate, cruise, accelerate",
            from: (0.0, 0.0),
            to: (2.0, 1.0),
            limits: unit,
            duration: Some(4.0),
            expect: [4.0, 0.5, 1.0, 3.0, 0.5, 0.5, 1.0],
        },
        Row {
            name: "accelerate then cruise into the goal",
            from: (0.0, 0.0),
            to: (3.0, 1.0),
            limits: unit,
            duration: None,
            expect: [3.5, 1.0, 1.0, 2.5, 1.0, 0.0, 0.0],
        },
        Row {
            name: "brake past the goal and come back",
            from: (0.0, 1.0),
            to: (0.2, 0.0),
            limits: unit,
            duration: None,
            expect: [1.0 + 2.0 * s, 1.0 + s, -1.0, 0.0, -s, s, 1.0],
        },
        Row {
            name: "back up for a run-up to the final velocity",
            from: (0.0, 0.0),
            to: (0.2, 1.0),
            limits: unit,
            duration: None,
            expect: [1.0 + 2.0 * s, s, -1.0, 0.0, -s, 1.0 + s, 1.0],
        },
        Row {
            name: "start moving away from the goal",
            from: (0.0, -0.5),
            to: (1.0, 0.0),
            limits: unit,
            duration: None,
            expect: [2.625, 1.5, 1.0, 0.125, 1.0, 1.0, -1.0],
        },
        Row {
            name: "cruise all the way",
            from: (0.0, 1.0),
            to: (3.0, 1.0),
            limits: unit,
            duration: None,
            expect: [3.0, 0.0, 0.0, 3.0, 1.0, 0.0, 0.0],
        },
        Row {
            name: "reverse by one ramp",
            from: (0.0, 1.0),
            to: (0.0, -1.0),
            limits: unit,
            duration: None,
            expect: [2.0, 0.0, 0.0, 0.0, 1.0, 2.0, -1.0],
        },
        Row {
            name: "at speed, goal near: shortest",
            from: (0.0, 1.0),
            to: (0.5, 1.0),
            limits: unit,
            duration: None,
            expect: [0.5, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0],
        },
        Row {
            name: "at speed, goal near: a little longer, dip",
            from: (0.0, 1.0),
            to: (0.5, 1.0),
            limits: unit,
            duration: Some(0.55),
            expect: [
                0.55,
                1.0 - vc55,
                -1.0,
                0.55 - 2.0 * (1.0 - vc55),
                vc55,
                1.0 - vc55,
                1.0,
            ],
        },
        Row {
            name: "at speed, goal near: past the blocked interval, back and forth",
            from: (0.0, 1.0),
            to: (0.5, 1.0),
            limits: unit,
            duration: Some(4.0),
            expect: [
                4.0,
                1.0 - vc4,
                -1.0,
                4.0 - 2.0 * (1.0 - vc4),
                vc4,
                1.0 - vc4,
                1.0,
            ],
        },
        Row {
            name: "start above the velocity limit (C lowered): brake first",
            from: (0.0, 2.0),
            to: (10.0, 0.0),
            limits: unit,
            duration: None,
            expect: [10.0, 0.0, 0.0, 8.0, 1.0, 1.0, -1.0],
        },
        Row {
            name: "other limits, trapezoid",
            from: (1.0, 0.0),
            to: (-9.0, 0.0),
            limits: (2.0, 4.0),
            duration: None,
            expect: [5.5, 0.5, -4.0, 4.5, -2.0, 0.5, 4.0],
        },
    ]
}

fn law(row: &Row) -> Result<Profile, AxisError> {
    let mv = AxisMove::new(
        AxisState::new(row.from.0, row.from.1),
        AxisState::new(row.to.0, row.to.1),
    );
    let limits = Limits::new(row.limits.0, row.limits.1)?;
    match row.duration {
        None => mv.shortest(&limits),
        Some(t) => mv.with_duration(&limits, t),
    }
}

#[test]
fn figure_iii_3_cases() {
    for row in rows() {
        let p = law(&row).unwrap_or_else(|e| panic!("{}: {e}", row.name));
        let got = [
            p.duration(),
            p.acceleration_time(),
            p.acceleration(),
            p.cruise_time(),
            p.cruise_velocity(),
            p.deceleration_time(),
            p.deceleration(),
        ];
        for (k, (g, e)) in got.iter().zip(row.expect.iter()).enumerate() {
            assert!(
                (g - e).abs() < 1e-9,
                "{}: field {k} is {g}, expected {e}",
                row.name
            );
        }
        // the phases, integrated, land on the goal
        let last = p.phases()[3];
        let pos = last.pos + last.vel * last.duration + 0.5 * last.acc * last.duration.powi(2);
        assert!((pos - row.to.0).abs() < 1e-9, "{}: ends at {pos}", row.name);
        assert!(
            (last.vel + last.acc * last.duration - row.to.1).abs() < 1e-9,
            "{}",
            row.name
        );
    }
}

#[test]
fn braking_past_the_goal_turns_where_the_axis_stops() {
    // from (0, 1) at a = 1 the axis stops 0.5 further, then comes back to 0.2
    let mv = AxisMove::new(AxisState::new(0.0, 1.0), AxisState::at_rest(0.2));
    let p = mv.shortest(&Limits::new(1.0, 1.0).unwrap()).unwrap();
    let top = p.sample(1.0);
    assert!((top.pos - 0.5).abs() < 1e-12 && top.vel.abs() < 1e-12);
}

#[test]
fn blocked_interval_of_an_axis_at_speed() {
    let mv = AxisMove::new(AxisState::new(0.0, 1.0), AxisState::new(0.5, 1.0));
    let limits = Limits::new(1.0, 1.0).unwrap();
    let d = mv.durations(&limits).unwrap();
    let b = d.blocked.expect("blocked");
    assert!((b.from - (2.0 - 2.0f64.sqrt())).abs() < 1e-12);
    assert!((b.until - (2.0 + 2.0f64.sqrt())).abs() < 1e-12);
    match mv.with_duration(&limits, 1.0) {
        Err(AxisError::DurationBlocked {
            requested,
            from,
            until,
        }) => {
            assert_eq!(requested, 1.0);
            assert_eq!((from, until), (b.from, b.until));
        }
        other => panic!("expected a blocked duration, got {other:?}"),
    }
    // both ends of the interval are feasible: a dip to √½, and a dip to −√½
    let at_from = mv.with_duration(&limits, b.from).unwrap();
    assert!((at_from.cruise_velocity() - 0.5f64.sqrt()).abs() < 1e-9);
    let at_until = mv.with_duration(&limits, b.until).unwrap();
    assert!((at_until.cruise_velocity() + 0.5f64.sqrt()).abs() < 1e-9);
    assert_eq!(d.next_feasible(1.0), b.until);
    assert_eq!(d.next_feasible(0.52), 0.52);
}

#[test]
fn too_short_reports_the_shortest() {
    let mv = AxisMove::rest_to_rest(0.0, 3.0);
    let limits = Limits::new(1.0, 1.0).unwrap();
    assert_eq!(
        mv.with_duration(&limits, 3.0),
        Err(AxisError::DurationTooShort {
            requested: 3.0,
            shortest: 4.0
        })
    );
}

#[test]
fn invalid_inputs_are_errors() {
    let mv = AxisMove::rest_to_rest(0.0, 1.0);
    assert!(matches!(
        Limits::new(0.0, 1.0),
        Err(AxisError::InvalidLimits { .. })
    ));
    assert!(matches!(
        Limits::new(1.0, f64::NAN),
        Err(AxisError::InvalidLimits { .. })
    ));
    let bad = Limits {
        velocity: -1.0,
        acceleration: 1.0,
    };
    assert!(matches!(
        mv.shortest(&bad),
        Err(AxisError::InvalidLimits { .. })
    ));
    let limits = Limits::new(1.0, 1.0).unwrap();
    assert!(matches!(limits.scaled(0.0), Err(AxisError::InvalidSpeed { value }) if value == 0.0));
    assert!(matches!(
        limits.scaled(1.5),
        Err(AxisError::InvalidSpeed { .. })
    ));
    let fast_goal = AxisMove::new(AxisState::at_rest(0.0), AxisState::new(1.0, 2.0));
    assert_eq!(
        fast_goal.shortest(&limits),
        Err(AxisError::FinalVelocityOverLimit {
            velocity: 2.0,
            limit: 1.0
        })
    );
    let nan = AxisMove::rest_to_rest(0.0, f64::INFINITY);
    assert!(matches!(
        nan.shortest(&limits),
        Err(AxisError::NotFinite {
            what: "goal position",
            ..
        })
    ));
    assert!(matches!(
        mv.with_duration(&limits, -1.0),
        Err(AxisError::InvalidDuration { .. })
    ));
}

#[test]
fn zero_move_takes_no_time() {
    let p = AxisMove::rest_to_rest(2.0, 2.0)
        .shortest(&Limits::new(1.0, 1.0).unwrap())
        .unwrap();
    assert_eq!(p.duration(), 0.0);
    assert_eq!(p.sample(5.0).pos, 2.0);
}
