// Two equations that both contain only `der(x)`, and none `der(y)`, leave `der(y)` undetermined:
// the structurally singular coefficient matrix is reported at the state `y`.

model_dsl::model! {
    pub model Coupled {
        params { a, b }
        states { x, y }

        der(x) == a * x + y;
        2 * der(x) == b * y;
    }
}

fn main() {}
