// A state declared twice is reported at its second declaration.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v, x }

        der(x) == v;
        m * der(v) == -k * x;
    }
}

fn main() {}
