// Two `let`s defined in terms of each other are reported at the use that closes the cycle.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        let force = -k * x + damping;
        let damping = 0.1 * force;

        der(x) == v;
        m * der(v) == force;
    }
}

fn main() {}
