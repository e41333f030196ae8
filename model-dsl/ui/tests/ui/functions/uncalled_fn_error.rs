// An error in the body of a `fn` that no equation calls is still reported.

model_dsl::model! {
    pub model Damped {
        params { m, k, d }
        states { x, v }

        fn damper(s) { d * s * slope }

        der(x) == v;
        m * der(v) == -k * x;
    }
}

fn main() {}
