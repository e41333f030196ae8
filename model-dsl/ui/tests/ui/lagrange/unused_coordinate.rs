// A coordinate that appears in no energy and no virtual work is reported on its declaration.

model_dsl::model! {
    pub model Pair {
        params { m, k }
        coordinates { x, z }
        kinetic 1/2 * m * der(x)^2;
        potential 1/2 * k * x^2;
    }
}

fn main() {}
