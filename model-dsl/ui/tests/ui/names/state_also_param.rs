// A name declared both as a parameter and as a state is reported at the state's declaration,
// saying what it already is.

model_dsl::model! {
    pub model Oscillator {
        params { m, k, x }
        states { x, v }

        der(x) == v;
        m * der(v) == -k * x;
    }
}

fn main() {}
