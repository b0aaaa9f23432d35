//! Structure-aware fuzz target of the configuration checks: every number of the Table II
//! robot and the Example 1 gait is kept, scaled, replaced by raw bits or by a special value
//! (0, -0, -1, tiny, huge, NaN, infinities) as the bytes say. The structs go through
//! `validate`, through JSON and `from_json_str` (NaN and infinities become `null`), and
//! through `Step::new`; none may panic, and a struct that validates must also load from its
//! own JSON.

#![no_main]

use libfuzzer_sys::arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use stride_dynamics::{FootCom, Robot};
use stride_gait::Gait;
use stride_biped::Step;

const TABLE2: &str = include_str!("../../data/robots/table2.json");
const EXAMPLE1: &str = include_str!("../../data/gaits/example1.json");

const EDGE_VALUES: [f64; 11] = [
    0.0,
    -0.0,
    -1.0,
    1e-300,
    1e300,
    f64::MIN_POSITIVE,
    f64::EPSILON,
    f64::MAX,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

/// `base` kept, scaled by a factor in [0, 3], replaced by raw bits or by a special value.
fn vary(u: &mut Unstructured, base: f64) -> Result<f64> {
    Ok(match u.int_in_range(0..=3u8)? {
        0 => base,
        1 => base * f64::from(u.int_in_range(0..=300u16)?) / 100.0,
        2 => f64::from_bits(u.arbitrary()?),
        _ => EDGE_VALUES[usize::from(u.int_in_range(0..=10u8)?)],
    })
}

fn run(data: &[u8]) -> Result<()> {
    let mut u = Unstructured::new(data);
    let (Ok(mut robot), Ok(mut gait)) = (
        Robot::from_json_str(TABLE2, "table2.json"),
        Gait::from_json_str(EXAMPLE1, "example1.json"),
    ) else {
        return Ok(());
    };
    robot.gravity = vary(&mut u, robot.gravity)?;
    let l = &mut robot.links;
    l.foot.length = vary(&mut u, l.foot.length)?;
    l.foot.mass = vary(&mut u, l.foot.mass)?;
    l.foot.inertia = vary(&mut u, l.foot.inertia)?;
    l.foot.com = FootCom::Offset([vary(&mut u, 0.01)?, vary(&mut u, 0.05)?]);
    for link in [&mut l.shin, &mut l.thigh, &mut l.trunk] {
        link.length = vary(&mut u, link.length)?;
        link.mass = vary(&mut u, link.mass)?;
        link.inertia = vary(&mut u, link.inertia)?;
        link.com = vary(&mut u, link.com)?;
    }
    let g = &mut robot.foot_geometry;
    g.heel = vary(&mut u, g.heel)?;
    g.toe = vary(&mut u, g.toe)?;
    g.height = vary(&mut u, g.height)?;
    let t = &mut robot.torque_limits;
    t.ankle = vary(&mut u, t.ankle)?;
    t.knee = vary(&mut u, t.knee)?;
    t.hip = vary(&mut u, t.hip)?;
    gait.step_length = vary(&mut u, gait.step_length)?;
    gait.s_c = vary(&mut u, gait.s_c)?;
    gait.mu = vary(&mut u, gait.mu)?;
    let p = &mut gait.pattern;
    p.x_s = vary(&mut u, p.x_s)?;
    p.x_e = if u.arbitrary()? {
        1.0 + p.x_s
    } else {
        vary(&mut u, p.x_e)?
    };
    p.theta = vary(&mut u, p.theta)?;
    p.apex_x = vary(&mut u, p.apex_x)?;
    p.apex_height = vary(&mut u, p.apex_height)?;
    p.hip_margin = vary(&mut u, p.hip_margin)?;
    p.hip_bob = vary(&mut u, p.hip_bob)?;

    let robot_valid = robot.validate().is_ok();
    let gait_valid = gait.validate().is_ok();
    if let (Ok(robot_text), Ok(gait_text)) =
        (serde_json::to_string(&robot), serde_json::to_string(&gait))
    {
        let loaded_robot = Robot::from_json_str(&robot_text, "robot.json");
        let loaded_gait = Gait::from_json_str(&gait_text, "gait.json");
        assert!(
            !robot_valid || loaded_robot.is_ok(),
            "a valid robot does not load from its JSON: {loaded_robot:?}"
        );
        assert!(
            !gait_valid || loaded_gait.is_ok(),
            "a valid gait does not load from its JSON: {loaded_gait:?}"
        );
    }
    let _ = Step::new(robot, gait);
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(data);
});
