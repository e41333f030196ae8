// Two equations with the same coefficients of `der(x)` and `der(v)`: structurally regular, but
// the coefficient matrix [[1, 1], [1, 1]] is singular for every parameter set; reported at the
// second equation.

model_dsl::model! {
    pub model Dependent {
        states { x, v }

        der(x) + der(v) == v;
        der(x) + der(v) == -x;
    }
}

fn main() {}
