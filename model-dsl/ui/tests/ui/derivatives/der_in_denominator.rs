// A derivative in a denominator is reported at the derivative.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        der(x) == v;
        m / der(v) == -k * x;
    }
}

fn main() {}
