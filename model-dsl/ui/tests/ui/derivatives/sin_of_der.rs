// A derivative inside a function (`sin(der(v))`) is reported at the derivative.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        der(x) == v;
        m * sin(der(v)) == -k * x;
    }
}

fn main() {}
