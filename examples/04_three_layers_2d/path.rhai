// Nozzle path of example 04 (2D longitudinal section: x along the print, y up): three layers of
// 0.2 m at the printing speed v = 5 cm/s, each one layer height (2 cm) above the one before, the
// nozzle jumping back to x = 0 between layers with no time gap. The outlet centre waits 0.8 s at
// the start while the first material falls the standoff h = 2 cm (at v_in = Q/d = 2.5 cm/s).
let speed = 0.05;        // printing speed v, m/s
let standoff = 0.02;     // outlet height h above the bed (and above each layer), m
let layer_height = 0.02; // the nominal layer height k_Q h, m
let length = 0.2;        // length of a layer, m
let time_gap = 0.0;      // pause between layers, s

let first = line([0.0, standoff, 0.0], [length, standoff, 0.0], speed);
let second = first.translate([0.0, layer_height, 0.0]);
let third = first.translate([0.0, 2.0 * layer_height, 0.0]);
let path = first.stack(second, time_gap).stack(third, time_gap).start_at(0.8);
