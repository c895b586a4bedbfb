// A single straight bead: the nozzle moves 0.5 m along +x at 5 cm/s, 10 mm above the bed, and
// extrudes the flow rate Q = k_Q v h d (numerics §12) after a 1 s ramp, until it stops.
let speed = 0.05;      // printing speed v, m/s
let standoff = 0.01;   // nozzle height h above the bed, m
let diameter = 0.02;   // nozzle diameter d, m

let path = line([0.0, 0.0, standoff], [0.5, 0.0, standoff], speed);
let rate = ramp(0.0, path.end_time(), 1.0, flow_rate(1.0, speed, standoff, diameter));
