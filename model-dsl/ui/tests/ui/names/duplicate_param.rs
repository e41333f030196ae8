// A parameter declared twice is reported at its second declaration.

model_dsl::model! {
    pub model Oscillator {
        params { m, k, m }
        states { x, v }

        der(x) == v;
        m * der(v) == -k * x;
    }
}

fn main() {}
