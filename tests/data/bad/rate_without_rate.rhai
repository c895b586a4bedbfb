// Bad-input corpus (docs/robustness.md): a process script with a nozzle path but no `rate`.
let path = line([0.0, 0.02, 0.0], [0.2, 0.02, 0.0], 0.05);
