// An error in the body of a `fn` that is inlined at two calls is reported once, in the body.

model_dsl::model! {
    pub model TwoMasses {
        params { m1, m2, stiffness }
        states { x1, v1, x2, v2 }

        fn spring(a, b) { stiffnes * (a - b) }

        der(x1) == v1;
        der(x2) == v2;
        m1 * der(v1) == -spring(x1, x2);
        m2 * der(v2) == spring(x1, x2);
    }
}

fn main() {}
