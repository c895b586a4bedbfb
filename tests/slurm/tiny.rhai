// The study of tests/slurm/run.sh: the elastic wall of example 01, coarse (well under a second in
// the dev profile), at two stiffnesses; the settlement as the metric.
let base = "../../examples/01_elastic_wall/scene.toml";
let runs = [];
for g in [30.04e3, 60.08e3] {
    runs.push(#{
        label: `G${g / 1000.0}k`,
        set: #{
            "materials.concrete.parameters.shear_modulus": g,
            "mesh.divisions": [4, 1, 2],
            "time.dt": 0.5,
            "output.every": 0,
        },
    });
}
fn metrics(s) { #{ settlement_mm: -1000.0 * s.probes.top_settlement, steps: s.counters.steps } }
