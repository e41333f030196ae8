// A `require` that names no parameter (it always holds or always fails) is reported at the
// `require`.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        const g = 9.81;
        states { x, v }

        require g > 0, "gravity points down";

        der(x) == v;
        m * der(v) == -k * x;
    }
}

fn main() {}
