// Folding the numbers of `(1e200 * a)^2` overflows f64 (1e400): reported on the power.

model_dsl::model! {
    pub model Overflow {
        params { a }
        states { x }

        der(x) == -(1e200 * a)^2 * x;
    }
}

fn main() {}
