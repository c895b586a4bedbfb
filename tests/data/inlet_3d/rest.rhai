// A nozzle at rest at the origin (tests/tests/inlet_3d.rs): the line starts long after the run.
let path = line([0.0, 0.0, 0.0], [0.1, 0.0, 0.0], 0.05).start_at(1000.0);
