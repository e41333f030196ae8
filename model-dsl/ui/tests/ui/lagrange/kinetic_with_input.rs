// A kinetic energy that depends on an input (whose time derivative is unknown) is reported.

model_dsl::model! {
    pub model Cart {
        params { m }
        coordinates { x }
        inputs { w }
        kinetic 1/2 * m * (der(x) - w)^2;
    }
}

fn main() {}
