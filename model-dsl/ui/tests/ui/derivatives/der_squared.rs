// A derivative raised to a power (`der(v)^2`) is reported at the derivative: the equations must
// be linear in the derivatives.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        der(x) == v;
        m * der(v)^2 == -k * x;
    }
}

fn main() {}
