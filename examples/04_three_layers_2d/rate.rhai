// Inlet rate of example 04, per unit depth (plane strain): Q = k_Q v h with k_Q = 1, v = 5 cm/s,
// h = 2 cm (numerics §12), ramped up over the first 0.2 s and flowing through the whole print
// (zero time gap: the next layer's slot is filled at the instant the nozzle jumps); it stops when
// the nozzle ends the third layer, 0.8 s + 3 × 0.2 m / 5 cm/s = 12.8 s.
let q = 1.0 * 0.05 * 0.02;   // m²/s
let rate = ramp(0.0, 12.8, 0.2, q);
