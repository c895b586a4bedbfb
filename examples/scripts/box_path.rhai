// A hollow box wall: a 0.6 m × 0.4 m rounded rectangle (corner radius 50 mm) printed in 5 layers
// 10 mm apart, with 20 s between layers during which the inlet is closed.
let speed = 0.05;      // m/s
let layer_height = 0.01;
let diameter = 0.02;

let wall = rounded_rectangle([0.0, 0.0, layer_height], 0.6, 0.4, 0.05, speed);
let path = layers(wall, 5, layer_height, 20.0);

let rate = ramp(path.start_time(), path.end_time(), 0.5, flow_rate(1.0, speed, layer_height, diameter));
for gap in path.dwells() {
    rate = rate.pause(gap[0], gap[1]);
}
