// Inlet rate of example 02, per unit depth (plane strain): Q = k_Q v h with k_Q = 1, v = 5 cm/s,
// h = 2 cm (numerics §12; the 3D Q = k_Q v h d per unit layer width), ramped up over the first
// 0.2 s and stopped when the nozzle reaches the end of its path (0.8 s + 0.2 m / 5 cm/s = 4.8 s).
let q = 1.0 * 0.05 * 0.02;   // m²/s
let rate = ramp(0.0, 4.8, 0.2, q);
