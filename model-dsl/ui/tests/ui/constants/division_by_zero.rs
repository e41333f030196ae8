// A division by the number 0 is reported at the denominator.

model_dsl::model! {
    pub model DivZero {
        states { x }

        der(x) == x / 0;
    }
}

fn main() {}
