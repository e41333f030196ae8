// An equation written in a model from energies is reported: its forces belong in
// `virtual_work`.

model_dsl::model! {
    pub model Cart {
        params { m, k }
        coordinates { x }
        kinetic 1/2 * m * der(x)^2;
        potential 1/2 * k * x^2;
        der(x) == x_dot;
    }
}

fn main() {}
