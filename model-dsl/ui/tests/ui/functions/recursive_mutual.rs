// Mutual recursion (`f` calls `g` calls `f`) is reported at the call that closes the cycle,
// naming the cycle.

model_dsl::model! {
    pub model Damped {
        params { m, k }
        states { x, v }

        fn f(s) { 1 + g(s) }
        fn g(s) { 2 * f(s) }

        der(x) == v;
        m * der(v) == -k * x - f(v);
    }
}

fn main() {}
