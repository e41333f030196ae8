// An `if` without `else` is reported at the `if`.

model_dsl::model! {
    pub model Damped {
        params { m, k, d }
        states { x, v }

        fn damper(s) { if s >= 0 { d * s } }

        der(x) == v;
        m * der(v) == -k * x - damper(v);
    }
}

fn main() {}
