// A wavy bead given as a function of time, with an inlet that ramps up over 3 s, pauses from
// 10 s to 12 s (and ramps up again), and stops at 30 s.
//
// `fn path(t)` does not see the script's variables, so its numbers are written in it; a closure
// (`let path = |t| ...;`) would see them.
fn path(t) {
    let x = 0.04 * t;                  // 4 cm/s along +x
    let y = 0.01 * sin(2.0 * PI() * x / 0.2);  // ±1 cm, wavelength 0.2 m
    [x, y, 0.01]
}

let rate = ramp(0.0, 30.0, 3.0, 8e-6).pause(10.0, 12.0);
