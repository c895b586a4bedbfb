// Inlet rate of example 06, the half model's: Q = k_Q v h d/2 with k_Q = 1, v = 5 cm/s, h = 2 cm,
// d = 4 cm (numerics §12), m³/s, flowing through the whole print (zero time gap: the next
// layer's nozzle is filled at the instant the nozzle jumps); it stops when the nozzle ends the
// third layer, 0.6 s + 3 × 0.2 m / 5 cm/s = 12.6 s.
let q = 1.0 * 0.05 * 0.02 * 0.04 / 2.0;
let rate = ramp(0.0, 12.6, 0.0, q);
