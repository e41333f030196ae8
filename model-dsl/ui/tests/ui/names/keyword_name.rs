// A declared name that is a Rust keyword (it would be a field of the emitted `Params`) is
// reported at the declaration.

model_dsl::model! {
    pub model Oscillator {
        params { m, k, type }
        states { x, v }

        der(x) == v;
        m * der(v) == -k * x;
    }
}

fn main() {}
