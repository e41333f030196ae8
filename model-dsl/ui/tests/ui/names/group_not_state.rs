// A state group that lists a name that is not a state is reported at that name.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }
        group motion { x, k }

        der(x) == v;
        m * der(v) == -k * x;
    }
}

fn main() {}
