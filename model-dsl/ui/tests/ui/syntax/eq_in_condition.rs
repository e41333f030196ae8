// `==` as an `if` condition (exact equality of reals) is reported at the `==`.

model_dsl::model! {
    pub model Damped {
        params { m, k, d }
        states { x, v }

        fn damper(s) { if s == 0 { 0 } else { d * s } }

        der(x) == v;
        m * der(v) == -k * x - damper(v);
    }
}

fn main() {}
