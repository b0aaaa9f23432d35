//! Fuzz target of the configuration loader: arbitrary bytes as a robot file and a gait
//! file, split at the first NUL byte (without one, the same text is given to both). Neither
//! loader may panic, whatever the bytes; when both files load, neither may `Step::new`
//! (the walking pattern and its reach check over the whole step).

#![no_main]

use libfuzzer_sys::fuzz_target;
use stride_dynamics::Robot;
use stride_gait::Gait;
use stride_biped::Step;

fuzz_target!(|data: &[u8]| {
    let (robot_bytes, gait_bytes) = match data.iter().position(|&b| b == 0) {
        Some(k) => (&data[..k], &data[k + 1..]),
        None => (data, data),
    };
    let robot_text = String::from_utf8_lossy(robot_bytes);
    let gait_text = String::from_utf8_lossy(gait_bytes);
    let robot = Robot::from_json_str(&robot_text, "fuzz-robot.json");
    let gait = Gait::from_json_str(&gait_text, "fuzz-gait.json");
    if let (Ok(robot), Ok(gait)) = (robot, gait) {
        // Either a step or a typed error; both are fine, a panic is not.
        let _ = Step::new(robot, gait);
    }
});
