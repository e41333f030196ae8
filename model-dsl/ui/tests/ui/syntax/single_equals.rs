// `=` written for `==` in an equation is reported at the `=`.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        der(x) = v;
        m * der(v) == -k * x;
    }
}

fn main() {}
