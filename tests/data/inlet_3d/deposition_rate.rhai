// Inlet rate of the 3D deposition (tests/tests/inlet_3d.rs), the half model's: Q = k_Q v h d/2
// with k_Q = 1, v = 5 cm/s, h = 2 cm, d = 4 cm (numerics §12), from t = 0 until the nozzle
// reaches the end of its path (0.6 s + 0.12 m / 5 cm/s = 3.0 s), m³/s.
let q = 1.0 * 0.05 * 0.02 * 0.04 / 2.0;
let rate = ramp(0.0, 3.0, 0.0, q);
