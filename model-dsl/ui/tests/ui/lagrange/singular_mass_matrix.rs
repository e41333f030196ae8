// A kinetic energy without the velocity of one coordinate (`y` moves only through its
// potential) gives a structurally singular mass matrix, reported on that coordinate.

model_dsl::model! {
    pub model Pair {
        params { m, k }
        coordinates { x, y }
        kinetic 1/2 * m * der(x)^2;
        potential 1/2 * k * (x - y)^2;
    }
}

fn main() {}
