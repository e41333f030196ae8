// More equations than states plus unknowns is reported at the model's name, with both counts.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        der(x) == v;
        m * der(v) == -k * x;
        der(x) + der(v) == v - k * x / m;
    }
}

fn main() {}
