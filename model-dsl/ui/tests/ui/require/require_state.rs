// A `require` that involves a state (it is checked on the parameters alone) is reported at the
// `require`, naming the state.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        require m > 0, "the mass must be positive";
        require x < 1, "the spring breaks beyond 1 m";

        der(x) == v;
        m * der(v) == -k * x;
    }
}

fn main() {}
