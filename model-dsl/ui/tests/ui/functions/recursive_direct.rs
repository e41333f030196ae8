// A `fn` that calls itself is reported at the recursive call.

model_dsl::model! {
    pub model Damped {
        params { m, k }
        states { x, v }

        fn friction(s) { 1 + friction(s) }

        der(x) == v;
        m * der(v) == -k * x - friction(v);
    }
}

fn main() {}
