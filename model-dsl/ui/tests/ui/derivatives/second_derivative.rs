// `der()` of an expression that already contains `der()` (a second derivative) is reported at
// the inner argument.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        der(x) == v;
        m * der(der(x)) == -k * x;
    }
}

fn main() {}
