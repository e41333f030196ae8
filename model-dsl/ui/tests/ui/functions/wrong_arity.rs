// A user `fn` called with the wrong number of arguments is reported at the call, with the
// expected arguments.

model_dsl::model! {
    pub model Damped {
        params { m, k, d }
        states { x, v }

        fn damper(s, coefficient) { coefficient * s }

        der(x) == v;
        m * der(v) == -k * x - damper(v, d, 2);
    }
}

fn main() {}
